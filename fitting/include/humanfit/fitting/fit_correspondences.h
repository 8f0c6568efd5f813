#pragma once
// The correspondences of one round of the fit, against the current posed body:
//   scan -> model  each scan point's closest point on the model surface (face, barycentrics)
//   model -> scan  each chosen model vertex's nearest scan point
// Pairs whose normals disagree by more than the threshold are dropped (only when the
// scan has normals; scan normals must point out of the body).

#include <Eigen/Core>
#include <vector>

#include "humanfit/core/closest_point.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh.h"
#include "humanfit/core/mesh_normals.h"  // faceNormals, vertexNormals
#include "humanfit/fitting/model_point.h"

namespace humanfit {

struct Correspondence {
  ModelPoint model_point;
  int scan_index = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // plane normal for point-to-plane
  double squared_distance = 0.0;                     // |model point - scan point|^2 when paired
};

// Inputs: model_surface (already updated to vertices), scan points #P by 3, scan normals
// (#P by 3 or empty), cos_threshold = cos(normal threshold). The pair normal is the model
// face normal.
std::vector<Correspondence> scanToModelCorrespondences(const MeshClosestPoint& model_surface, const Points& vertices,
                                                       const Triangles& faces, const Points& scan,
                                                       const Points& scan_normals, double cos_threshold);

// Inputs: vertices #V by 3 (posed), the model vertices to pair, a k-d tree over the scan,
// scan normals (or empty). The pair normal is the scan normal (zero if none).
std::vector<Correspondence> modelToScanCorrespondences(const Points& vertices, const Triangles& faces,
                                                       const std::vector<int>& model_vertices, const KdTree& scan_tree,
                                                       const Points& scan_normals, double cos_threshold);

}  // namespace humanfit
