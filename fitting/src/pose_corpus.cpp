// The corpus cases (shape, heading, scan kind, scan seed), their scans and the finger
// vertices (pose_corpus.h). The pose families are in pose_corpus_families.cpp.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/pose_corpus.h"

namespace humanfit {
namespace {

// The depth scanner's defaults (virtual_scanner.h) that scanCorpusCase relies on.
constexpr double kCameraHeightFraction = 0.72;
constexpr double kCameraDistance = 2.5;

// True when every vertex lies inside the image of every camera on the scanner's ring at
// this distance and height (the same pinhole model as virtual_scanner_depth.cpp: cameras
// around the bounding box centre's vertical axis, looking at the centre, +Y up), with 2%
// of the half-width and half-height to spare.
bool everyViewSeesAll(const Points& vertices, const VirtualScanOptions& options) {
  const Eigen::Vector3d lower = vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d upper = vertices.colwise().maxCoeff().transpose();
  const Eigen::Vector3d centre = 0.5 * (lower + upper);
  const double height = lower.y() + options.camera_height_fraction * (upper.y() - lower.y());
  const double half_height = 0.98 * std::tan(0.5 * options.vertical_field_of_view_degrees * M_PI / 180.0);
  const double half_width = half_height * options.image_width / options.image_height;
  for (int v = 0; v < options.num_views; ++v) {
    const double azimuth = options.first_view_azimuth_degrees * M_PI / 180.0 + 2.0 * M_PI * v / options.num_views;
    const Eigen::Vector3d position(centre.x() + options.camera_distance * std::sin(azimuth), height,
                                   centre.z() + options.camera_distance * std::cos(azimuth));
    const Eigen::Vector3d forward = (centre - position).normalized();
    const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d up = right.cross(forward);
    for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
      const Eigen::Vector3d offset = vertices.row(i).transpose() - position;
      const double depth = offset.dot(forward);
      if (depth <= 0.0) return false;
      if (std::abs(offset.dot(right)) > half_width * depth || std::abs(offset.dot(up)) > half_height * depth) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

std::string corpusScanKindName(CorpusScanKind kind) {
  switch (kind) {
    case CorpusScanKind::Remesh:
      return "remesh";
    case CorpusScanKind::Cloud:
      return "cloud";
    case CorpusScanKind::Depth:
      return "depth";
  }
  throw Error("corpusScanKindName: unknown scan kind " + std::to_string(static_cast<int>(kind)));
}

std::vector<CorpusCase> corpusCases(const BodyModel& model, const std::vector<CorpusPose>& poses,
                                    const CorpusOptions& options) {
  validateCorpusOptions(options);
  std::mt19937_64 random(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  const int num_shape = std::min(10, model.numShapeComponents());
  std::vector<CorpusCase> cases;
  cases.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const CorpusPose& pose = poses[i];
    if (pose.pose.size() != 3 * model.numJoints() || !pose.pose.allFinite()) {
      throw Error("corpusCases: pose " + std::to_string(i) + " (\"" + pose.name + "\") has " +
                  std::to_string(pose.pose.size()) + " values, expected 3 x " + std::to_string(model.numJoints()) +
                  " finite ones");
    }
    CorpusCase c;
    c.name = pose.name;
    c.family = pose.family;
    c.truth = BodyParameters::restPose(model);
    c.truth.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
    for (int k = 0; k < num_shape; ++k) c.truth.shape[k] = std::clamp(normal(random), -2.5, 2.5);
    const double heading = angle(random);
    c.truth.pose = pose.pose;
    const Eigen::Matrix3d root =
        Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix() * axisAngleToRotation(pose.pose.data());
    const Eigen::AngleAxisd root_axis_angle{Eigen::Quaterniond(root)};
    c.truth.pose.segment<3>(0) = root_axis_angle.angle() * root_axis_angle.axis();
    c.kind = options.kinds[i % options.kinds.size()];
    c.scan_seed = random();
    cases.push_back(std::move(c));
  }
  return cases;
}

VirtualScanOptions corpusScanOptions(const BodyModel& model, const CorpusCase& c, const CorpusOptions& options) {
  VirtualScanOptions scan;
  scan.noise_mm = options.noise_mm;
  scan.seed = c.scan_seed;
  switch (c.kind) {
    case CorpusScanKind::Remesh:
      scan.mode = ScanMode::RemeshedSurface;
      scan.remesh_vertices = options.scan_points;
      break;
    case CorpusScanKind::Cloud:
      scan.mode = ScanMode::SurfaceSamples;
      scan.num_points = options.scan_points;
      break;
    case CorpusScanKind::Depth: {
      scan.mode = ScanMode::DepthViews;
      scan.num_views = 4;
      scan.num_holes = 4;
      // As bench_registration.cpp: a standing body fills about 1/8 of a 640x480 view at
      // 2.5 m; scale the image so the four views give about scan_points points.
      const double factor = std::sqrt(options.scan_points / 4.0 / (640.0 * 480.0 / 8.0));
      scan.image_width = std::max(8, static_cast<int>(640 * factor));
      scan.image_height = std::max(6, static_cast<int>(480 * factor));
      // The rig stays where it would be for this person standing: cameras at 0.72 of the
      // standing height above the posed body's lowest point.
      BodyParameters standing = c.truth;
      standing.pose.setZero();
      const Points standing_vertices = posedMesh(model, standing).vertices;
      const Points posed = posedMesh(model, c.truth).vertices;
      const double standing_height = standing_vertices.col(1).maxCoeff() - standing_vertices.col(1).minCoeff();
      const double posed_height = posed.col(1).maxCoeff() - posed.col(1).minCoeff();
      scan.camera_height_fraction = kCameraHeightFraction * std::max(standing_height, posed_height) / posed_height;
      scan.camera_distance = kCameraDistance;
      for (int step = 0; step < 30 && !everyViewSeesAll(posed, scan); ++step) scan.camera_distance *= 1.1;
      // That rule of thumb gives about a third of scan_points on the default body (a body
      // covers less of the image than 1/8, and grazing hits are dropped): scan once at that
      // size and scale the image by the square root of the shortfall.
      const int trial_points = virtualScanOfBody(model, c.truth, scan).numPoints();
      const double correction = std::sqrt(static_cast<double>(options.scan_points) / std::max(1, trial_points));
      scan.image_width = std::max(8, static_cast<int>(std::lround(scan.image_width * correction)));
      scan.image_height = std::max(6, static_cast<int>(std::lround(scan.image_height * correction)));
      break;
    }
  }
  return scan;
}

VirtualScan scanCorpusCase(const BodyModel& model, const CorpusCase& c, const CorpusOptions& options) {
  return virtualScanOfBody(model, c.truth, corpusScanOptions(model, c, options));
}

std::vector<bool> fingerVertices(const BodyModel& model) {
  const std::vector<int> joints = dominantJoints(model);
  std::vector<bool> fingers(model.numVertices(), false);
  for (int v = 0; v < model.numVertices(); ++v)
    fingers[v] = joints[v] >= 0 && isFingerJoint(model.joint_names[joints[v]]);
  return fingers;
}

std::vector<bool> handVertices(const BodyModel& model) {
  const std::vector<int> joints = dominantJoints(model);
  std::vector<bool> hand = fingerVertices(model);
  for (int v = 0; v < model.numVertices(); ++v) {
    hand[v] = hand[v] || (joints[v] >= 0 && model.joint_names[joints[v]].rfind("hand_", 0) == 0);
  }
  return hand;
}

}  // namespace humanfit
