#pragma once
// A point of the body model's surface: one vertex, or a point of a model triangle given by
// its corners and barycentric weights. The fit's correspondences pair these with scan points.

namespace humanfit {

struct ModelPoint {
  int num_corners = 1;  // 1 (a vertex) or 3 (a point on a triangle)
  int vertices[3] = {-1, -1, -1};
  double weights[3] = {1.0, 0.0, 0.0};  // barycentrics, summing to one
};

}  // namespace humanfit
