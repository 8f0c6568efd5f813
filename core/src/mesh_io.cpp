// Extension dispatch and the validation shared by every format; the formats themselves
// live in ply_io.cpp, obj_io.cpp, off_io.cpp and xyz_io.cpp, and assimp_io.cpp reads every
// other format Assimp knows.

#include "humanfit/core/mesh_io.h"

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "mesh_formats.h"
#include "text_parsing.h"

namespace humanfit {
namespace {

using detail::MeshFileData;
using detail::MeshFileView;

enum class FileFormat { Ply, Obj, Off, Xyz, Assimp };

// The main formats read through Assimp, for messages and --help texts.
const char* const kAssimpExamples = ".stl .gltf .glb .fbx .3mf .dae";

// Whether a format named by its extension may be read through Assimp, or only written.
enum class Access { Read, Write };

// The format named by the extension of `path`, among those `accepted` lists (".ply .obj"),
// or, for reading, any other that Assimp reads.
FileFormat formatOf(const std::string& path, const std::string& accepted, const std::string& action, Access access) {
  const std::string extension = detail::lowercaseExtension(path);
  const bool known = !extension.empty() && (accepted + " ").find(extension + " ") != std::string::npos;
  if (!known) {
    const bool assimp = extension != ".xyz" && detail::assimpReadsExtension(extension);
    if (assimp && access == Access::Read) return FileFormat::Assimp;
    std::string message = "cannot " + action + " '" + path + "': ";
    message += extension.empty() ? "the file name has no extension" : "unknown extension '" + extension + "'";
    message += " (expected " + accepted;
    if (access == Access::Read) message += std::string(", or a format Assimp reads such as ") + kAssimpExamples;
    message += ")";
    if (extension == ".xyz") message += "; .xyz files hold point clouds";
    if (assimp) message += "; " + extension + " files are read, not written";
    throw Error(message);
  }
  if (extension == ".ply") return FileFormat::Ply;
  if (extension == ".obj") return FileFormat::Obj;
  if (extension == ".off") return FileFormat::Off;
  return FileFormat::Xyz;
}

MeshFileData readMeshFile(const std::string& path, FileFormat format, MeshFileUnits* units) {
  detail::FileReader file(path);
  MeshFileData data;
  MeshFileUnits read_units;
  switch (format) {
    case FileFormat::Ply:
      data = detail::readPly(path, file);
      break;
    case FileFormat::Obj:
      data = detail::readObj(path, file);
      break;
    case FileFormat::Off:
      data = detail::readOff(path, file);
      break;
    case FileFormat::Xyz:
      data = detail::readXyz(path, file);
      break;
    case FileFormat::Assimp:
      data = detail::readWithAssimp(path, read_units);
      break;
  }
  if (units != nullptr) *units = read_units;
  if (data.vertices.numPoints() == 0) throw Error(path + ": has no vertices");
  requireFiniteRows(data.vertices.points, path + ": ", "vertex", "coordinate");
  requireFiniteRows(data.vertices.normals, path + ": ", "vertex", "normal");
  return data;
}

bool isPlyWord(const std::string& name) {
  if (name.empty()) return false;
  for (const char character : name) {
    if (character <= ' ' || character > '~') return false;
  }
  return true;
}

// Checks everything a writer relies on, before any file is created.
void validateForWriting(const std::string& path, const MeshFileView& mesh, const char* items) {
  const std::string prefix = "cannot write '" + path + "': ";
  const Eigen::Index count = mesh.vertices.rows();
  if (count == 0) throw Error(prefix + "there are no " + std::string(items));
  if (mesh.normals.rows() != 0 && mesh.normals.rows() != count) {
    throw Error(prefix + "there are " + std::to_string(mesh.normals.rows()) + " normals for " + std::to_string(count) +
                " " + items);
  }
  if (mesh.colors.rows() != 0 && mesh.colors.rows() != count) {
    throw Error(prefix + "there are " + std::to_string(mesh.colors.rows()) + " colours for " + std::to_string(count) +
                " " + items);
  }
  for (const auto& [name, values] : mesh.scalars) {
    if (values.size() != count) {
      throw Error(prefix + "scalar '" + name + "' has " + std::to_string(values.size()) + " values for " +
                  std::to_string(count) + " " + items);
    }
    if (!isPlyWord(name)) throw Error(prefix + "scalar name '" + name + "' is empty or has white space");
    for (const char* reserved : {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}) {
      if (name == reserved) throw Error(prefix + "scalar name '" + name + "' clashes with a standard vertex property");
    }
  }
  requireFiniteRows(mesh.vertices, prefix, "vertex", "coordinate");
  requireFiniteRows(mesh.normals, prefix, "vertex", "normal");
  requireFaceIndicesInRange(mesh.faces, count, prefix);
}

void writeMeshFile(const std::string& path, FileFormat format, const MeshFileView& mesh,
                   const MeshWriteOptions& options) {
  writeFileAtomically(path, [&](std::ostream& stream) {
    try {
      switch (format) {
        case FileFormat::Ply:
          detail::writePly(mesh, options, stream);
          break;
        case FileFormat::Obj:
          detail::writeObj(mesh, options, stream);
          break;
        case FileFormat::Off:
          detail::writeOff(mesh, options, stream);
          break;
        case FileFormat::Xyz:
          detail::writeXyz(mesh, options, stream);
          break;
        case FileFormat::Assimp:
          break;  // formatOf refuses to write through Assimp
      }
    } catch (const Error& error) {
      throw Error("cannot write '" + path + "': " + error.what());
    }
  });
}

}  // namespace

TriangleMesh readMesh(const std::string& path, MeshFileUnits* units) {
  MeshFileData data = readMeshFile(path, formatOf(path, ".ply .obj .off", "read a mesh from", Access::Read), units);
  if (data.faces.rows() == 0) {
    const std::string instead = data.instead_of_faces.empty() ? "" : " (only " + data.instead_of_faces + ")";
    throw Error(path + ": has no faces" + instead + "; read it as a point cloud");
  }
  TriangleMesh mesh;
  mesh.vertices = std::move(data.vertices.points);
  mesh.faces = std::move(data.faces);
  mesh.normals = std::move(data.vertices.normals);
  mesh.colors = std::move(data.vertices.colors);
  return mesh;
}

PointCloud readPointCloud(const std::string& path) {
  Triangles faces;
  return readPointCloud(path, faces);
}

PointCloud readPointCloud(const std::string& path, Triangles& faces, MeshFileUnits* units) {
  MeshFileData data =
      readMeshFile(path, formatOf(path, ".ply .xyz .obj .off", "read a point cloud from", Access::Read), units);
  faces = std::move(data.faces);
  return std::move(data.vertices);
}

bool fileHasFaces(const std::string& path) {
  const FileFormat format = formatOf(path, ".ply .xyz .obj .off", "read", Access::Read);
  detail::FileReader file(path);
  MeshFileUnits units;
  switch (format) {
    case FileFormat::Ply:
      return detail::plyHasFaces(path, file);
    case FileFormat::Obj:
      return detail::objHasFaces(file);
    case FileFormat::Off:
      return detail::offHasFaces(path, file);
    case FileFormat::Xyz:
      return false;
    case FileFormat::Assimp:
      return detail::readWithAssimp(path, units).faces.rows() > 0;
  }
  return false;
}

void writeMesh(const TriangleMesh& mesh, const std::string& path, const MeshWriteOptions& options) {
  const FileFormat format = formatOf(path, ".ply .obj .off", "write a mesh to", Access::Write);
  static const std::map<std::string, Eigen::VectorXd> kNoScalars;
  const MeshFileView view{mesh.vertices, mesh.normals, mesh.colors, kNoScalars, mesh.faces};
  validateForWriting(path, view, "vertices");
  if (mesh.numFaces() == 0)
    throw Error("cannot write '" + path + "': the mesh has no faces; write it as a point cloud");
  writeMeshFile(path, format, view, options);
}

void writePointCloud(const PointCloud& cloud, const std::string& path, const MeshWriteOptions& options) {
  const FileFormat format = formatOf(path, ".ply .xyz .obj .off", "write a point cloud to", Access::Write);
  static const Triangles kNoFaces;
  const MeshFileView view{cloud.points, cloud.normals, cloud.colors, cloud.scalars, kNoFaces};
  validateForWriting(path, view, "points");
  writeMeshFile(path, format, view, options);
}

}  // namespace humanfit
