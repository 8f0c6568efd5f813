#pragma once
// Loop subdivision (C. Loop, "Smooth subdivision surfaces based on triangles", MSc thesis,
// University of Utah 1987) by OpenMesh's uniform Loop subdivider
// (OpenMesh/Tools/Subdivider/Uniform/LoopT.hh): every triangle is split into four, new edge
// vertices are placed at 3/8 (a + b) + 1/8 (c + d) (interior edges; midpoints on boundary
// edges) and old vertices are smoothed with Warren's weights beta(n). One level turns
// #V vertices, #E edges and #F faces into #V + #E vertices and 4 #F faces; the original
// vertices keep their indices 0..#V-1 (moved by the smoothing), the edge vertices follow.
// Used to give the model mesh a finer resolution for scans finer than it.
#include "humanfit/core/mesh.h"

namespace humanfit {

// Subdivides `mesh` `levels` times (levels >= 0; 0 returns a copy without normals/colours).
// Inputs: a manifold triangle mesh (#V >= 3 finite vertices, #F >= 1 faces with indices in
// range, no repeated corner in a face). Normals and colours are dropped; the result carries
// recomputed area-weighted vertex normals.
// Throws humanfit::Error on an empty or invalid mesh, a negative level count, or a mesh
// OpenMesh cannot represent (a non-manifold edge or vertex: the face is named).
TriangleMesh loopSubdivide(const TriangleMesh& mesh, int levels = 1);

}  // namespace humanfit
