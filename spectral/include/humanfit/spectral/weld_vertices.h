#pragma once
// Merging duplicate vertices (same position up to a tolerance), so that a scan's unwelded
// seams become shared edges instead of boundaries before its Laplacian is built.

#include <Eigen/Core>

#include "humanfit/core/mesh.h"

namespace humanfit {

struct WeldResult {
  TriangleMesh mesh;             // welded vertices (first occurrence kept), faces re-indexed;
                                 // faces that collapse (two equal corners) are dropped
  Eigen::VectorXi welded_index;  // #V_in: index in mesh.vertices of each input vertex
  int merged_vertices = 0;       // #V_in - #V_out
  int dropped_faces = 0;
};

// Inputs:
//   mesh       vertices #V by 3, faces #F by 3
//   tolerance  vertices closer than this (metres) are merged; 0 merges exact duplicates
// Normals and colours of kept vertices are carried over.
// Throws humanfit::Error on a negative tolerance or an invalid mesh.
WeldResult weldDuplicateVertices(const TriangleMesh& mesh, double tolerance = 0.0);

}  // namespace humanfit
