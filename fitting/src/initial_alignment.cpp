// Principal-axes candidates refined by short rigid ICP runs; see the header.
#include "humanfit/fitting/initial_alignment.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_transform.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_normals.h"
#include "trimmed_mean.h"

namespace humanfit {
namespace {

// The squared distance (metres^2) a scan point counts with when its closest model face
// faces the other way (scored with normals).
constexpr double kOppositeSquared = 0.05 * 0.05;

struct Similarity {  // x -> scale * rotation * x + translation
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
};

// One ICP step: pairs (closest model point, scan point), then Umeyama on all of them or,
// with `outliers`, on those within the robust cutoff. Returns the trimmed mean squared
// scan -> model distance before the step.
double icpStep(const MeshClosestPoint& model_surface, const Points& scan, const InitialAlignmentOptions& options,
               Similarity& transform, const Points& scan_normals = Points(), const Points& face_normals = Points()) {
  const int count = static_cast<int>(scan.rows());
  Points in_model_frame(count, 3);
  for (int i = 0; i < count; ++i) {
    in_model_frame.row(i) =
        (transform.rotation.transpose() * (scan.row(i).transpose() - transform.translation) / transform.scale)
            .transpose();
  }
  std::vector<SurfacePoint> closest;
  model_surface.closestAll(in_model_frame, closest);
  std::vector<double> squared(count);
  for (int i = 0; i < count; ++i) squared[i] = transform.scale * transform.scale * closest[i].squared_distance;
  if (scan_normals.rows() == count) {  // a pair facing opposite ways counts as far
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d normal = transform.rotation * face_normals.row(closest[i].face).transpose();
      if (normal.dot(scan_normals.row(i).transpose()) < 0.0) squared[i] = std::max(squared[i], kOppositeSquared);
    }
  }
  double cutoff_squared = std::numeric_limits<double>::infinity();
  if (options.outliers) {
    std::vector<double> lengths(count);
    for (int i = 0; i < count; ++i) lengths[i] = std::sqrt(squared[i]);
    const double cutoff = robustLengthCutoff(lengths, options.outliers_cutoff_factor, options.outliers_min_cutoff);
    cutoff_squared = cutoff * cutoff;
  }
  Eigen::Matrix3Xd source(3, count), target(3, count);
  int kept = 0;
  for (int i = 0; i < count; ++i) {
    if (squared[i] > cutoff_squared) continue;
    source.col(kept) = closest[i].point;
    target.col(kept) = scan.row(i).transpose();
    ++kept;
  }
  const double score = trimmedMean(squared, scoreKeptFraction(options.outliers));
  if (kept < 3) return score;
  const Eigen::Matrix4d fitted = Eigen::umeyama(source.leftCols(kept), target.leftCols(kept), options.fit_scale);
  const Eigen::Matrix3d linear = fitted.topLeftCorner<3, 3>();
  transform.scale = options.fit_scale ? std::cbrt(linear.determinant()) : 1.0;
  transform.rotation = linear / transform.scale;
  transform.translation = fitted.topRightCorner<3, 1>();
  return score;
}

double modelToScanScore(const Points& model_points, const KdTree& scan_tree, const Similarity& transform) {
  std::vector<double> squared(model_points.rows());
  for (Eigen::Index j = 0; j < model_points.rows(); ++j) {
    const Eigen::Vector3d moved =
        transform.scale * transform.rotation * model_points.row(j).transpose() + transform.translation;
    scan_tree.nearest(moved, &squared[j]);
  }
  return trimmedMean(squared);
}

}  // namespace

InitialAlignment alignBodyToScan(const BodyModel& model, const Points& scan, const BodyParameters& start,
                                 const InitialAlignmentOptions& options, const Points& scan_normals) {
  validateInitialAlignmentOptions(options);
  if (scan.rows() < 3) {
    throw Error("initial alignment: the scan has " + std::to_string(scan.rows()) + " points; at least 3 are needed");
  }
  ForwardOptions no_blend_shapes;
  no_blend_shapes.use_pose_blend_shapes = false;  // as the fit evaluates the model
  const BodyState<double> start_state = evaluateBody(model, start, no_blend_shapes);
  TriangleMesh start_mesh;
  start_mesh.vertices = start_state.vertices;
  start_mesh.faces = model.faces;
  const MeshClosestPoint model_surface(start_mesh);
  if (scan_normals.rows() != 0 && scan_normals.rows() != scan.rows()) {
    throw Error("initial alignment: " + std::to_string(scan_normals.rows()) + " normals for " +
                std::to_string(scan.rows()) + " scan points");
  }
  const Points scan_subset = evenlyStridedRows(scan, options.max_points);
  const Points normal_subset = scan_normals.rows() > 0 ? evenlyStridedRows(scan_normals, options.max_points) : Points();
  const Points face_normals = scan_normals.rows() > 0 ? faceNormals(start_mesh.vertices, start_mesh.faces) : Points();
  const KdTree scan_tree(scan_subset);
  const Points model_subset = evenlyStridedRows(start_mesh.vertices, options.max_points);

  // Principal axes of the scan.
  const Eigen::RowVector3d scan_centroid = scan_subset.colwise().mean();
  const Points centred = scan_subset.rowwise() - scan_centroid;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(centred.transpose() * centred);
  const Eigen::Vector3d up = axes.eigenvectors().col(2);  // largest eigenvalue last
  const Eigen::Vector3d side = axes.eigenvectors().col(1);
  const Eigen::VectorXd heights = centred * up;
  const double scan_height = heights.maxCoeff() - heights.minCoeff();
  const Eigen::Vector3d model_centroid = start_mesh.vertices.colwise().mean().transpose();
  // The model's frame as (long axis, second axis, their cross product) columns.
  Eigen::Matrix3d model_axes;
  model_axes << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // (+Y, +Z, +X)
  if (options.axes_from_start) {
    const Points model_centred = start_mesh.vertices.rowwise() - model_centroid.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> model_pca(model_centred.transpose() * model_centred);
    model_axes.col(0) = model_pca.eigenvectors().col(2);
    model_axes.col(1) = model_pca.eigenvectors().col(1);
    model_axes.col(2) = model_axes.col(0).cross(model_axes.col(1));
  }
  const Eigen::VectorXd model_heights = start_mesh.vertices * model_axes.col(0);
  const double model_height = model_heights.maxCoeff() - model_heights.minCoeff();
  InitialAlignment best;
  best.height_ratio = scan_height / model_height;
  best.score = std::numeric_limits<double>::infinity();

  const bool known_up = options.up.squaredNorm() > 0.0;
  std::vector<Similarity> candidates;
  std::vector<double> scores;
  for (double sign : {1.0, -1.0}) {
    const Eigen::Vector3d model_up = sign * up;
    for (int r = 0; r < options.num_rotations; ++r) {
      const double angle = 2.0 * M_PI * r / options.num_rotations;
      const Eigen::Vector3d facing = std::cos(angle) * side + std::sin(angle) * model_up.cross(side);
      Similarity transform;
      Eigen::Matrix3d scan_axes;
      scan_axes << model_up, facing, model_up.cross(facing);
      transform.rotation = scan_axes * model_axes.transpose();
      if (known_up && transform.rotation.col(1).dot(options.up.normalized()) < options.min_up_cosine) continue;
      transform.scale = options.fit_scale ? best.height_ratio : 1.0;
      transform.translation = scan_centroid.transpose() - transform.scale * transform.rotation * model_centroid;
      for (int iteration = 0; iteration < options.icp_iterations; ++iteration) {
        icpStep(model_surface, scan_subset, options, transform);
      }
      Similarity scored = transform;
      double score = icpStep(model_surface, scan_subset, options, scored, normal_subset, face_normals);
      if (!options.partial) score += modelToScanScore(model_subset, scan_tree, transform);
      candidates.push_back(transform);
      scores.push_back(score);
    }
  }
  if (candidates.empty()) {
    throw Error(
        "initial alignment: no candidate orientation keeps the model's +Y within the allowed angle of the "
        "given up direction; check the up direction");
  }
  const size_t best_index = static_cast<size_t>(std::min_element(scores.begin(), scores.end()) - scores.begin());
  // Facing (model +Z) of a candidate in the scan's frame.
  const Eigen::Vector3d best_facing = candidates[best_index].rotation.col(2);
  size_t reversed_index = best_index;
  double reversed_score = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < candidates.size(); ++c) {
    if (candidates[c].rotation.col(2).dot(best_facing) < 0.0 && scores[c] < reversed_score) {
      reversed_score = scores[c];
      reversed_index = c;
    }
  }
  best.score = scores[best_index];
  best.reversed_score = reversed_score;
  best.parameters = transformBodyParameters(model, start, candidates[best_index].rotation, candidates[best_index].scale,
                                            candidates[best_index].translation);
  best.reversed = transformBodyParameters(model, start, candidates[reversed_index].rotation,
                                          candidates[reversed_index].scale, candidates[reversed_index].translation);
  return best;
}

}  // namespace humanfit
