// Reading time of one 200k-triangle mesh (a torus of 100k vertices with normals) stored as
// binary PLY (the project's own reader) and as GLB, FBX and binary STL (read through Assimp,
// welded back into the same 100k vertices). The PLY is written by writeMesh, the others by
// Assimp's exporters in the setup, into a temporary folder removed at exit. Assimp 5.2's
// binary FBX exporter writes files its own importer refuses ("FBX-Tokenize ... block offset
// is out of range"): that benchmark reports the error, and a binary FBX written here (as
// scanners' exporters write one: control points, polygons, normals per corner) stands in,
// beside Assimp's ascii FBX.
//
// Run: bench_mesh_formats [--benchmark_filter=...]
// "Time" is the wall time of one readMesh; the counters give the file's size in MB and the
// vertices and faces read back.
#include <assimp/Exporter.hpp>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../tests/test_support/fbx_writer.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"

namespace humanfit {
namespace {

constexpr int kAround = 500;  // steps around the torus's axis
constexpr int kTube = 200;    // steps around its tube: 100k vertices, 200k triangles

TriangleMesh torus() {
  TriangleMesh mesh;
  mesh.vertices.resize(kAround * kTube, 3);
  mesh.normals.resize(kAround * kTube, 3);
  mesh.faces.resize(2 * kAround * kTube, 3);
  for (int i = 0; i < kAround; ++i) {
    const double u = 2 * M_PI * i / kAround;
    for (int j = 0; j < kTube; ++j) {
      const double v = 2 * M_PI * j / kTube;
      const Eigen::RowVector3d normal(std::cos(u) * std::cos(v), std::sin(v), std::sin(u) * std::cos(v));
      const Eigen::RowVector3d centre(std::cos(u), 0, std::sin(u));
      mesh.vertices.row(i * kTube + j) = 0.5 * centre + 0.15 * normal;
      mesh.normals.row(i * kTube + j) = normal;
      const int a = i * kTube + j, b = ((i + 1) % kAround) * kTube + j, c = i * kTube + (j + 1) % kTube,
                d = ((i + 1) % kAround) * kTube + (j + 1) % kTube;
      mesh.faces.row(2 * a) << a, c, b;
      mesh.faces.row(2 * a + 1) << b, c, d;
    }
  }
  return mesh;
}

// The mesh as an Assimp scene of one mesh under the root node. Its UnitScaleFactor (100:
// metres) is for the FBX exporter, which otherwise states centimetres.
std::unique_ptr<aiScene> sceneOf(const TriangleMesh& mesh) {
  auto scene = std::make_unique<aiScene>();
  scene->mMetaData = aiMetadata::Alloc(1);
  scene->mMetaData->Set(0, "UnitScaleFactor", 100.0);
  scene->mRootNode = new aiNode("torus");
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh };
  aiMesh& out = *scene->mMeshes[0];
  out.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  out.mNumVertices = mesh.numVertices();
  out.mVertices = new aiVector3D[out.mNumVertices];
  out.mNormals = new aiVector3D[out.mNumVertices];
  for (int v = 0; v < mesh.numVertices(); ++v) {
    out.mVertices[v] = aiVector3D(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
    out.mNormals[v] = aiVector3D(mesh.normals(v, 0), mesh.normals(v, 1), mesh.normals(v, 2));
  }
  out.mNumFaces = mesh.numFaces();
  out.mFaces = new aiFace[out.mNumFaces];
  for (int f = 0; f < mesh.numFaces(); ++f) {
    out.mFaces[f].mNumIndices = 3;
    out.mFaces[f].mIndices =
        new unsigned[3]{static_cast<unsigned>(mesh.faces(f, 0)), static_cast<unsigned>(mesh.faces(f, 1)),
                        static_cast<unsigned>(mesh.faces(f, 2))};
  }
  return scene;
}

// The files, written once on first use.
struct Files {
  std::filesystem::path folder;
  std::string ply, glb, fbx, fbx_ascii, fbx_own, stl;
  Files() {
    folder = std::filesystem::temp_directory_path() / ("humanfit_bench_mesh_formats_" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder);
    const TriangleMesh mesh = torus();
    ply = (folder / "torus.ply").string();
    writeMesh(mesh, ply);
    const std::unique_ptr<aiScene> scene = sceneOf(mesh);
    Assimp::Exporter exporter;
    glb = exportAs(exporter, *scene, "glb2", "torus.glb");
    fbx = exportAs(exporter, *scene, "fbx", "torus.fbx");
    fbx_ascii = exportAs(exporter, *scene, "fbxa", "torus_ascii.fbx");
    stl = exportAs(exporter, *scene, "stlb", "torus.stl");
    fbx_own = (folder / "torus_binary.fbx").string();
    std::ofstream(fbx_own, std::ios::binary) << testing::binaryFbx(mesh, 100);
  }
  ~Files() {
    std::error_code ignored;
    std::filesystem::remove_all(folder, ignored);
  }
  std::string exportAs(Assimp::Exporter& exporter, const aiScene& scene, const char* format, const char* name) const {
    const std::string path = (folder / name).string();
    if (exporter.Export(&scene, format, path) != aiReturn_SUCCESS) {
      throw std::runtime_error(std::string("Assimp cannot export ") + format + ": " + exporter.GetErrorString());
    }
    return path;
  }
};

const Files& files() {
  static const Files instance;
  return instance;
}

void readBenchmark(benchmark::State& state, const std::string Files::*member) {
  const std::string& path = files().*member;
  TriangleMesh mesh;
  try {
    mesh = readMesh(path);
  } catch (const Error& error) {
    state.SkipWithError(error.what());
    return;
  }
  // The same surface came back: as many vertices and faces, and the same bounding box.
  static const TriangleMesh original = torus();
  const Points& vertices = original.vertices;
  const double box_error =
      std::max((mesh.vertices.colwise().minCoeff() - vertices.colwise().minCoeff()).cwiseAbs().maxCoeff(),
               (mesh.vertices.colwise().maxCoeff() - vertices.colwise().maxCoeff()).cwiseAbs().maxCoeff());
  if (mesh.numVertices() != original.numVertices() || mesh.numFaces() != original.numFaces() || box_error > 1e-6) {
    state.SkipWithError(("read back " + std::to_string(mesh.numVertices()) + " vertices, " +
                         std::to_string(mesh.numFaces()) + " faces, bounding box off by " + std::to_string(box_error) +
                         " m")
                            .c_str());
    return;
  }
  for (auto _ : state) {
    mesh = readMesh(path);
    benchmark::DoNotOptimize(mesh.vertices.data());
  }
  state.counters["file_MB"] = std::filesystem::file_size(path) / 1e6;
  state.counters["vertices"] = mesh.numVertices();
  state.counters["faces"] = mesh.numFaces();
}

BENCHMARK_CAPTURE(readBenchmark, ply, &Files::ply)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readBenchmark, glb, &Files::glb)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readBenchmark, fbx, &Files::fbx)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readBenchmark, fbx_ascii, &Files::fbx_ascii)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readBenchmark, fbx_binary_written_here, &Files::fbx_own)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readBenchmark, stl, &Files::stl)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
