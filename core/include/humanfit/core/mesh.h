#pragma once
// Plain geometry types shared by every stage: a triangle mesh and a point cloud.
// Units are metres, +Y up, the body faces +Z (docs/ARCHITECTURE.md, "Conventions").

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace humanfit {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;         // #P by 3
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;         // #F by 3, vertex indices
using Colors = Eigen::Matrix<unsigned char, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #P by 3, RGB 0..255

// A triangle mesh. normals and colors are either empty or have one row per vertex.
struct TriangleMesh {
  Points vertices;
  Triangles faces;
  Points normals;
  Colors colors;

  int numVertices() const { return static_cast<int>(vertices.rows()); }
  int numFaces() const { return static_cast<int>(faces.rows()); }
  bool hasNormals() const { return normals.rows() > 0; }
  bool hasColors() const { return colors.rows() > 0; }
};

// A point cloud. normals, colors and each scalar field are either empty or have one
// entry per point. Scalars are named per-point values (a PLY vertex property such as
// "confidence" or "quality").
struct PointCloud {
  Points points;
  Points normals;
  Colors colors;
  std::map<std::string, Eigen::VectorXd> scalars;

  int numPoints() const { return static_cast<int>(points.rows()); }
  bool hasNormals() const { return normals.rows() > 0; }
  bool hasColors() const { return colors.rows() > 0; }
};

// An evenly strided subset of at most max_rows of the rows, in order: row r * #rows /
// max_rows for r < max_rows, or every row when there are no more than max_rows.
inline Points evenlyStridedRows(const Points& rows, int max_rows) {
  const Eigen::Index count = rows.rows();
  if (count <= max_rows) return rows;
  Points subset(max_rows, 3);
  for (int r = 0; r < max_rows; ++r) subset.row(r) = rows.row(static_cast<Eigen::Index>(r) * count / max_rows);
  return subset;
}

}  // namespace humanfit
