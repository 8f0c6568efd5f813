// The registration's self-check (self_check.h).
#include "humanfit/registration/self_check.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_normals.h"
#include "number_text.h"

namespace humanfit {
namespace {

constexpr double kInsideCosine = 0.8;

struct DistanceSummary {
  double mean = 0, p95 = 0;
};

DistanceSummary summarise(std::vector<double> distances) {
  DistanceSummary summary;
  if (distances.empty()) return summary;
  double sum = 0;
  for (double d : distances) sum += d;
  std::sort(distances.begin(), distances.end());
  summary.mean = sum / distances.size();
  summary.p95 = distances[static_cast<std::size_t>(0.95 * (distances.size() - 1))];
  return summary;
}

// Share of the distances over far_distance, among those counted (all when counted is empty).
double farFraction(const std::vector<double>& distances, const std::vector<bool>& counted, double far_distance) {
  int total = 0, far = 0;
  for (std::size_t v = 0; v < distances.size(); ++v) {
    if (!counted.empty() && !counted[v]) continue;
    ++total;
    far += distances[v] > far_distance;
  }
  return total > 0 ? static_cast<double>(far) / total : 0.0;
}

std::vector<double> pointsToSurface(const Points& points, const TriangleMesh& surface) {
  const MeshClosestPoint closest(surface);
  std::vector<SurfacePoint> hits;
  closest.closestAll(points, hits);
  std::vector<double> distances(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i) distances[i] = std::sqrt(hits[i].squared_distance);
  return distances;
}

// Distances to the scan: to its surface when it has faces, else to its nearest point. The
// search structure is built once for every set of points measured.
class ScanDistances {
 public:
  explicit ScanDistances(const TriangleMesh& scan) {
    if (scan.numFaces() > 0) {
      surface_ = std::make_unique<MeshClosestPoint>(scan);
    } else {
      points_ = std::make_unique<KdTree>(scan.vertices);
    }
  }

  std::vector<double> of(const Points& points) const {
    std::vector<double> distances(points.rows());
    if (surface_) {
      std::vector<SurfacePoint> hits;
      surface_->closestAll(points, hits);
      for (std::size_t i = 0; i < hits.size(); ++i) distances[i] = std::sqrt(hits[i].squared_distance);
    } else {
      for (Eigen::Index i = 0; i < points.rows(); ++i) {
        double squared = 0;
        points_->nearest(points.row(i).transpose(), &squared);
        distances[i] = std::sqrt(squared);
      }
    }
    return distances;
  }

 private:
  std::unique_ptr<MeshClosestPoint> surface_;
  std::unique_ptr<KdTree> points_;
};

bool isFinger(const std::string& joint_name, const std::vector<std::string>& prefixes) {
  for (const std::string& prefix : prefixes) {
    if (joint_name.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

// Each joint's part: the joint itself, or for a finger joint its first non-finger ancestor.
std::vector<int> jointParts(const BodyModel& model, const std::vector<std::string>& finger_prefixes) {
  std::vector<int> part(model.numJoints());
  for (int k = 0; k < model.numJoints(); ++k) {
    int p = k;
    while (p > 0 && isFinger(model.joint_names[p], finger_prefixes)) p = model.parents[p];
    part[k] = p;
  }
  return part;
}

// Number of bones between two joints of the kinematic tree.
int treeDistance(const BodyModel& model, int a, int b) {
  std::vector<int> depth_of_a(model.numJoints(), -1);
  int depth = 0;
  for (int j = a; j >= 0; j = model.parents[j]) depth_of_a[j] = depth++;
  depth = 0;
  for (int j = b; j >= 0; j = model.parents[j], ++depth) {
    if (depth_of_a[j] >= 0) return depth + depth_of_a[j];
  }
  return depth + static_cast<int>(depth_of_a.size());
}

// The skeleton's parts of each vertex: its largest skinning weight's joint, merged as above.
std::vector<int> vertexParts(const BodyModel& model, const std::vector<int>& joint_part) {
  std::vector<int> parts = dominantJoints(model);
  for (int& part : parts) part = part >= 0 ? joint_part[part] : 0;
  return parts;
}

// part_of: vertexParts of the model.
std::vector<PenetratingParts> penetrations(const BodyModel& model, const std::vector<int>& part_of,
                                           const Points& vertices, const SelfCheckOptions& options) {
  const Points normals = vertexNormals(vertices, model.faces);
  std::vector<std::vector<int>> members(model.numJoints());
  for (int v = 0; v < model.numVertices(); ++v) members[part_of[v]].push_back(v);
  std::vector<std::unique_ptr<KdTree>> trees(model.numJoints());
  for (int k = 0; k < model.numJoints(); ++k) {
    if (members[k].empty()) continue;
    Points points(static_cast<Eigen::Index>(members[k].size()), 3);
    for (std::size_t i = 0; i < members[k].size(); ++i) points.row(i) = vertices.row(members[k][i]);
    trees[k] = std::make_unique<KdTree>(points);
  }
  std::vector<PenetratingParts> found;
  for (int a = 0; a < model.numJoints(); ++a) {
    for (int b = 0; b < model.numJoints(); ++b) {
      if (!trees[a] || !trees[b] || treeDistance(model, a, b) < options.min_tree_distance) continue;
      PenetratingParts pair{model.joint_names[a], model.joint_names[b], 0, 0.0};
      for (int v : members[a]) {
        const Eigen::Vector3d point = vertices.row(v).transpose();
        double squared = 0;
        const int u = members[b][trees[b]->nearest(point, &squared)];
        const double distance = std::sqrt(squared);
        if (distance <= options.penetration_depth || distance > options.max_penetration_search) continue;
        // Inside: straight behind the nearest vertex, against its normal (outside a part,
        // or beside it at a concave junction, the offset leans away from the normal).
        const Eigen::Vector3d offset = point - vertices.row(u).transpose();
        if (offset.dot(normals.row(u).transpose()) < -kInsideCosine * distance) {
          ++pair.vertices;
          pair.deepest = std::max(pair.deepest, distance);
        }
      }
      if (pair.vertices > options.suspect_penetrating_vertices) found.push_back(pair);
    }
  }
  std::sort(found.begin(), found.end(),
            [](const PenetratingParts& x, const PenetratingParts& y) { return x.vertices > y.vertices; });
  return found;
}

// Partial scans: the vertices the scan could have seen, those whose nearest scan point is
// within partial_reach_distance and faces their way (normals within acos(partial_normal_cosine)).
// The back of a single view's body and the legs of a scan cropped at the waist are not.
// scan_tree: over scan.vertices.
std::vector<bool> supportableVertices(const Points& vertices, const Triangles& faces, const TriangleMesh& scan,
                                      const KdTree& scan_tree, const SelfCheckOptions& options) {
  Eigen::VectorXd squared;
  const Eigen::VectorXi nearest = scan_tree.nearestIndices(vertices, &squared);
  const Points normals = vertexNormals(vertices, faces);
  const double reach_squared = options.partial_reach_distance * options.partial_reach_distance;
  std::vector<bool> supportable(vertices.rows());
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
    supportable[v] =
        squared[v] <= reach_squared &&
        (scan.normals.rows() == 0 || normals.row(v).dot(scan.normals.row(nearest[v])) > options.partial_normal_cosine);
  }
  return supportable;
}

// Parts (fingers counted with their hand) most of whose counted vertices have no scan near
// them.
std::vector<UnsupportedPart> unsupportedParts(const BodyModel& model, const std::vector<int>& part_of,
                                              const std::vector<double>& distances, const std::vector<bool>& counted,
                                              const SelfCheckOptions& options) {
  std::vector<int> total(model.numJoints(), 0), far(model.numJoints(), 0);
  for (int v = 0; v < model.numVertices(); ++v) {
    if (!counted[v]) continue;
    ++total[part_of[v]];
    far[part_of[v]] += distances[v] > options.far_distance;
  }
  std::vector<UnsupportedPart> parts;
  for (int k = 0; k < model.numJoints(); ++k) {
    if (total[k] < options.min_part_vertices) continue;
    const double fraction = static_cast<double>(far[k]) / total[k];
    if (fraction > options.suspect_unsupported_part) parts.push_back({model.joint_names[k], fraction});
  }
  std::sort(parts.begin(), parts.end(),
            [](const UnsupportedPart& a, const UnsupportedPart& b) { return a.fraction > b.fraction; });
  return parts;
}

std::vector<std::string> jointsAtLimits(const BodyModel& model, const BodyParameters& parameters,
                                        const SelfCheckOptions& options) {
  const JointLimits limits = defaultJointLimits(model);
  std::vector<std::string> joints;
  for (int k = 1; k < model.numJoints(); ++k) {
    if (limits.excess(parameters.pose.segment<3>(3 * k), k) > options.limit_tolerance) {
      joints.push_back(model.joint_names[k]);
    }
  }
  return joints;
}

// Mean squared Mahalanobis distance per pose value, fingers held at the prior's mean.
double priorDistance(const BodyModel& model, const BodyParameters& parameters, const SelfCheckOptions& options) {
  const GaussianPosePrior prior = defaultPosePrior(model);
  Eigen::VectorXd pose = parameters.pose;
  int counted = 0;
  for (int k = 1; k < model.numJoints(); ++k) {
    if (isFinger(model.joint_names[k], options.finger_prefixes)) {
      pose.segment<3>(3 * k) = prior.mean().segment<3>(3 * k);
    } else {
      ++counted;
    }
  }
  return counted > 0 ? prior.mahalanobisSquared(pose) / (3.0 * counted) : 0.0;
}

std::string millimetres(double metres) { return fixed(1000.0 * metres, 1) + " mm"; }

}  // namespace

std::string registrationStatusName(RegistrationStatus status) {
  switch (status) {
    case RegistrationStatus::Ok:
      return "ok";
    case RegistrationStatus::Suspect:
      return "suspect";
    case RegistrationStatus::Failed:
      return "failed";
  }
  throw Error("unknown registration status " + std::to_string(static_cast<int>(status)));
}

std::string SelfCheck::oneLine() const {
  std::string line = registrationStatusName(status);
  for (std::size_t r = 0; r < reasons.size(); ++r) line += (r == 0 ? ": " : "; ") + reasons[r];
  return line;
}

SelfCheck checkRegistration(const BodyModel& model, const TriangleMesh& scan, const TriangleMesh& result,
                            const BodyParameters& parameters, const SelfCheckOptions& options) {
  validateSelfCheckOptions(options);
  if (scan.numVertices() == 0) throw Error("self-check: the scan has no points");
  if (result.numVertices() == 0 || result.numFaces() == 0) throw Error("self-check: the result has no faces");
  if (parameters.pose.size() != 3 * model.numJoints()) {
    throw Error("self-check: the parameters have " + std::to_string(parameters.pose.size()) +
                " pose values; the model has " + std::to_string(3 * model.numJoints()));
  }
  SelfCheck check;
  SelfCheckMeasures& m = check.measures;
  const std::vector<double> scan_distances = pointsToSurface(scan.vertices, result);
  const DistanceSummary scan_side = summarise(scan_distances);
  m.scan_to_result_mean = scan_side.mean;
  m.scan_to_result_p95 = scan_side.p95;
  m.unexplained_scan_fraction = farFraction(scan_distances, {}, options.far_distance);
  m.deep_unexplained_scan_fraction = farFraction(scan_distances, {}, options.deep_distance);
  const ScanDistances to_scan(scan);
  const std::vector<double> result_distances = to_scan.of(result.vertices);
  const DistanceSummary result_side = summarise(result_distances);
  m.result_to_scan_mean = result_side.mean;
  m.result_to_scan_p95 = result_side.p95;
  // Partial: one k-d tree of the scan serves the result's and the body's supportable vertices.
  const std::unique_ptr<KdTree> scan_tree = options.partial ? std::make_unique<KdTree>(scan.vertices) : nullptr;
  m.unsupported_result_fraction =
      farFraction(result_distances,
                  options.partial ? supportableVertices(result.vertices, result.faces, scan, *scan_tree, options)
                                  : std::vector<bool>(),
                  options.far_distance);
  ForwardOptions no_blend_shapes;
  no_blend_shapes.use_pose_blend_shapes = false;  // the body as the fit evaluated it
  const Points body = evaluateBody(model, parameters, no_blend_shapes).vertices;
  const std::vector<int> part_of = vertexParts(model, jointParts(model, options.finger_prefixes));
  m.penetrations = penetrations(model, part_of, body, options);
  const std::vector<bool> counted = options.partial ? supportableVertices(body, model.faces, scan, *scan_tree, options)
                                                    : std::vector<bool>(body.rows(), true);
  m.unsupported_parts = unsupportedParts(model, part_of, to_scan.of(body), counted, options);
  m.joints_at_limits = jointsAtLimits(model, parameters, options);
  m.prior_distance = priorDistance(model, parameters, options);
  m.shape_distance = parameters.shape.size() > 0 ? parameters.shape.squaredNorm() / parameters.shape.size() : 0.0;

  auto flag = [&](bool failed, bool suspect, const std::string& reason) {
    if (!failed && !suspect) return;
    check.reasons.push_back(reason);
    const RegistrationStatus status = failed ? RegistrationStatus::Failed : RegistrationStatus::Suspect;
    check.status = std::max(check.status, status);
  };
  const std::string far = millimetres(options.far_distance);
  flag(m.unexplained_scan_fraction > options.failed_unexplained_scan,
       m.unexplained_scan_fraction > options.suspect_unexplained_scan,
       percent(m.unexplained_scan_fraction) + " of the scan is farther than " + far + " from the result");
  flag(false, m.deep_unexplained_scan_fraction > options.suspect_deep_unexplained_scan,
       percent(m.deep_unexplained_scan_fraction) + " of the scan is farther than " +
           millimetres(options.deep_distance) + " from the result");
  const std::string seen = options.partial ? " the scan could have seen" : "";
  flag(m.unsupported_result_fraction > options.failed_unsupported_result,
       m.unsupported_result_fraction > options.suspect_unsupported_result,
       percent(m.unsupported_result_fraction) + " of the result" + seen + " is farther than " + far + " from the scan");
  for (const UnsupportedPart& part : m.unsupported_parts) {
    flag(false, true,
         percent(part.fraction) + " of " + part.part + seen + " is farther than " + far + " from the scan");
  }
  for (const PenetratingParts& pair : m.penetrations) {
    flag(false, true,
         pair.part + " passes through " + pair.through + " (" + std::to_string(pair.vertices) + " vertices, up to " +
             millimetres(pair.deepest) + " deep)");
  }
  if (static_cast<int>(m.joints_at_limits.size()) >= options.suspect_joints_at_limits) {
    std::string names;
    for (const std::string& name : m.joints_at_limits) names += (names.empty() ? "" : ", ") + name;
    flag(false, true, std::to_string(m.joints_at_limits.size()) + " joint(s) past their limits: " + names);
  }
  flag(false, m.prior_distance > options.suspect_prior_distance,
       "the pose is far from the prior (" + fixed(m.prior_distance, 2) + " per value)");
  flag(false, m.shape_distance > options.suspect_shape_distance,
       "the shape is far from the prior (mean squared shape coefficient " + fixed(m.shape_distance, 2) + ")");
  return check;
}

}  // namespace humanfit
