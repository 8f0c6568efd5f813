#pragma once
// Internal interface between mesh_io.cpp (extension dispatch and validation common to all
// formats) and the per-format readers and writers (ply_io.cpp, obj_io.cpp, off_io.cpp,
// xyz_io.cpp; assimp_io.cpp reads every other format).

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <string>
#include <string_view>

#include "humanfit/core/mesh.h"
#include "humanfit/core/mesh_io.h"
#include "file_reader.h"

namespace humanfit::detail {

// Everything a mesh file can hold: per-vertex data (positions, optional normals, colours,
// scalars) and faces, fan-triangulated (#F by 3, may be empty).
struct MeshFileData {
  PointCloud vertices;
  Triangles faces;
  // When there are no faces: what the file holds instead, for the message of a reader that
  // needs faces ("4 points and 2 lines"); empty when the format has nothing but faces.
  std::string instead_of_faces;
};

// What a writer writes: references to the caller's data, already validated (finite,
// consistent sizes, face indices in range). Empty normals, colors, faces or scalars are
// absent and not written.
struct MeshFileView {
  const Points& vertices;
  const Points& normals;
  const Colors& colors;
  const std::map<std::string, Eigen::VectorXd>& scalars;
  const Triangles& faces;
};

// Readers: `path` is only used in error messages; `file` is positioned at the start. Each
// reader checks the syntax, the counts and the face indices; mesh_io.cpp checks finiteness.
MeshFileData readPly(const std::string& path, FileReader& file);
MeshFileData readObj(const std::string& path, FileReader& file);
MeshFileData readOff(const std::string& path, FileReader& file);
MeshFileData readXyz(const std::string& path, FileReader& file);

// Every other format, through Assimp (assimp_io.cpp; mesh_io.h describes what is read).
// True when Assimp reads files with `extension` (lowercase, with its dot).
bool assimpReadsExtension(const std::string& extension);
// Reads `path` whole; `units` receives how its coordinates were brought to metres.
MeshFileData readWithAssimp(const std::string& path, MeshFileUnits& units);

// True when the file declares at least one face (PLY and OFF: from the header only).
bool plyHasFaces(const std::string& path, FileReader& file);
bool objHasFaces(FileReader& file);
bool offHasFaces(const std::string& path, FileReader& file);

// Writers: write the whole file to `stream`.
void writePly(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream);
void writeObj(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream);
void writeOff(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream);
void writeXyz(const MeshFileView& mesh, const MeshWriteOptions& options, std::ostream& stream);

// A colour channel read from a text format as 0..1 (`byte_range` false) or 0..255 (true),
// as a byte: scaled, rounded and clamped to 0..255 (NaN becomes 0).
inline unsigned char colorByteFromText(double value, bool byte_range) {
  const double scaled = byte_range ? value : value * 255.0;
  if (!(scaled > 0)) return 0;
  if (scaled >= 255) return 255;
  return static_cast<unsigned char>(std::lround(scaled));
}

// Appends rows to a #R by 3 row-major matrix, growing its storage geometrically (Eigen
// reallocates in place where it can, so large matrices are not copied on growth).
template <typename Matrix>
class RowAppender {
 public:
  using Scalar = typename Matrix::Scalar;
  // Room for `count` rows in all.
  void reserve(Eigen::Index count) {
    if (count > matrix_.rows()) matrix_.conservativeResize(count, 3);
  }
  void append(Scalar first, Scalar second, Scalar third) {
    if (size_ == matrix_.rows()) matrix_.conservativeResize(std::max<Eigen::Index>(1024, 2 * size_), 3);
    Scalar* row = matrix_.data() + 3 * size_;
    row[0] = first;
    row[1] = second;
    row[2] = third;
    ++size_;
  }
  Eigen::Index size() const { return size_; }
  // Row `index` (< size()).
  const Scalar* row(Eigen::Index index) const { return matrix_.data() + 3 * index; }
  // The rows appended so far (the appender is left empty).
  Matrix finish() {
    matrix_.conservativeResize(size_, 3);
    size_ = 0;
    return std::move(matrix_);
  }

 private:
  Matrix matrix_;
  Eigen::Index size_ = 0;
};

// Collects fan-triangulated polygons straight into a Triangles matrix.
class TriangleBuilder {
 public:
  // Room for `count` triangles (more are added as needed).
  void reserve(Eigen::Index count) { rows_.reserve(count); }
  // Adds the triangles (c0, c[i], c[i+1]) of a polygon of `count` >= 3 corners.
  void addPolygon(const int* corners, std::size_t count) {
    for (std::size_t corner = 1; corner + 1 < count; ++corner)
      rows_.append(corners[0], corners[corner], corners[corner + 1]);
  }
  Eigen::Index size() const { return rows_.size(); }
  // The triangles added so far (the builder is left empty).
  Triangles finish() { return rows_.finish(); }

 private:
  RowAppender<Triangles> rows_;
};

}  // namespace humanfit::detail
