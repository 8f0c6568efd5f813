#include "humanfit/registration/symmetry_check.h"

#include <Eigen/Geometry>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_normals.h"

namespace humanfit {
namespace {

enum Region { kCentre = 0, kUpperLeft, kUpperRight, kLowerLeft, kLowerRight, kNumRegions };

int mirrorRegion(int region) {
  switch (region) {
    case kUpperLeft:
      return kUpperRight;
    case kUpperRight:
      return kUpperLeft;
    case kLowerLeft:
      return kLowerRight;
    case kLowerRight:
      return kLowerLeft;
    default:
      return region;
  }
}

// The model's mirror map, or the vertex nearest each vertex's reflection x -> -x.
std::vector<int> mirrorMap(const BodyModel& model) {
  if (static_cast<int>(model.mirror.size()) == model.numVertices()) return model.mirror;
  Points reflected = model.template_vertices;
  reflected.col(0) *= -1.0;
  const Eigen::VectorXi nearest = KdTree(model.template_vertices).nearestIndices(reflected);
  return std::vector<int>(nearest.data(), nearest.data() + nearest.size());
}

// Any unit vector orthogonal to n.
Eigen::Vector3d orthogonal(const Eigen::Vector3d& n) {
  const Eigen::Vector3d axis = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(axis).normalized();
}

void swapThroughMirror(const std::vector<int>& mirror, const Eigen::VectorXi& vertex_regions,
                       const std::vector<bool>& regions, Eigen::VectorXi& map) {
  const Eigen::VectorXi before = map;
  for (int v = 0; v < map.size(); ++v) {
    if (regions[vertex_regions[v]]) map[v] = before[mirror[v]];
  }
}

}  // namespace

const std::vector<std::string>& regionNames() {
  static const std::vector<std::string> names = {"centre", "upper left", "upper right", "lower left", "lower right"};
  return names;
}

OrientationTriples orientationTriples(const BodyModel& model, double triple_radius, int max_triples) {
  if (model.faces.rows() == 0) throw Error("orientationTriples: the model template has no faces");
  if (!(triple_radius > 0) || max_triples < 1) {
    throw Error("orientationTriples: triple_radius must be > 0 and max_triples >= 1");
  }
  const Points& rest = model.template_vertices;
  const Points normals = vertexNormals(rest, model.faces);
  ForwardOptions joints_only;
  joints_only.use_pose_blend_shapes = false;
  joints_only.compute_vertices = false;
  const double root_height = evaluateBody(model, BodyParameters::restPose(model), joints_only).rest_joints(0, 1);

  OrientationTriples result;
  result.mirror = mirrorMap(model);
  result.vertex_regions.resize(rest.rows());
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const double x = rest(v, 0);
    const bool upper = rest(v, 1) > root_height;
    result.vertex_regions[v] = std::abs(x) < 0.03 ? kCentre
                               : x > 0            ? (upper ? kUpperLeft : kLowerLeft)
                                                  : (upper ? kUpperRight : kLowerRight);
  }
  const KdTree tree(rest);
  const int stride = std::max<int>(1, static_cast<int>(rest.rows()) / max_triples);
  std::vector<Eigen::Vector3i> triples;
  std::vector<int> regions;
  for (Eigen::Index v = 0; v < rest.rows(); v += stride) {
    const Eigen::Vector3d n = normals.row(v).transpose();
    if (!(n.squaredNorm() > 0.5)) continue;
    const Eigen::Vector3d t1 = orthogonal(n), t2 = n.cross(t1);
    const Eigen::Vector3d centre = rest.row(v).transpose();
    const int a = tree.nearest(centre + triple_radius * t1);
    const int b = tree.nearest(centre + triple_radius * t2);
    // Keep triples whose corners lie on the same sheet of surface, at about the radius.
    const Eigen::Vector3d da = rest.row(a).transpose() - centre, db = rest.row(b).transpose() - centre;
    if (da.norm() < 0.5 * triple_radius || db.norm() < 0.5 * triple_radius) continue;
    if (normals.row(a).dot(n) < 0.5 || normals.row(b).dot(n) < 0.5) continue;
    if (da.cross(db).dot(n) <= 0) continue;
    triples.emplace_back(static_cast<int>(v), a, b);
    regions.push_back(result.vertex_regions[v]);
  }
  result.triples.resize(static_cast<Eigen::Index>(triples.size()), 3);
  result.regions.resize(static_cast<Eigen::Index>(regions.size()));
  for (std::size_t t = 0; t < triples.size(); ++t) {
    result.triples.row(static_cast<Eigen::Index>(t)) = triples[t].transpose();
    result.regions[static_cast<Eigen::Index>(t)] = regions[t];
  }
  return result;
}

double orientationScore(const OrientationTriples& triples, const Eigen::VectorXi& template_to_scan,
                        const Points& scan_vertices, const Points& scan_normals, int region, int* scored) {
  int count = 0, kept = 0;
  for (Eigen::Index t = 0; t < triples.triples.rows(); ++t) {
    if (region >= 0 && triples.regions[t] != region) continue;
    const int v = template_to_scan[triples.triples(t, 0)];
    const int a = template_to_scan[triples.triples(t, 1)];
    const int b = template_to_scan[triples.triples(t, 2)];
    if (v < 0 || a < 0 || b < 0) continue;
    const Eigen::Vector3d pv = scan_vertices.row(v).transpose();
    const Eigen::Vector3d turn = (scan_vertices.row(a).transpose() - pv).cross(scan_vertices.row(b).transpose() - pv);
    if (turn.squaredNorm() == 0) continue;  // corners mapped onto one point or a line
    ++count;
    if (turn.dot(scan_normals.row(v).transpose()) > 0) ++kept;
  }
  if (scored) *scored = count;
  return count == 0 ? 0.5 : static_cast<double>(kept) / count;
}

std::string SymmetryReport::oneLine() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "orientation " << whole_body_before << " -> " << whole_body_after;
  for (const RegionOrientation& region : regions) out << "; " << region.name << " " << region.score_after;
  if (fixes.empty()) out << "; no fix needed";
  for (const std::string& fix : fixes) out << "; " << fix;
  return out.str();
}

SymmetryReport checkAndFixSymmetry(const OrientationTriples& triples, const Points& scan_vertices,
                                   const Points& scan_normals, Eigen::VectorXi& template_to_scan,
                                   double reliable_score) {
  const Eigen::Index num_template = triples.vertex_regions.size();
  if (template_to_scan.size() != num_template) {
    throw Error("checkAndFixSymmetry: the map has " + std::to_string(template_to_scan.size()) +
                " entries; the template has " + std::to_string(num_template) + " vertices");
  }
  if (scan_normals.rows() != scan_vertices.rows()) {
    throw Error("checkAndFixSymmetry: " + std::to_string(scan_normals.rows()) + " normals for " +
                std::to_string(scan_vertices.rows()) + " scan vertices");
  }
  for (Eigen::Index v = 0; v < num_template; ++v) {
    if (template_to_scan[v] < -1 || template_to_scan[v] >= scan_vertices.rows()) {
      throw Error("checkAndFixSymmetry: template vertex " + std::to_string(v) + " maps to scan vertex " +
                  std::to_string(template_to_scan[v]) + ", outside 0.." + std::to_string(scan_vertices.rows() - 1));
    }
  }
  auto score = [&](int region) {
    return orientationScore(triples, template_to_scan, scan_vertices, scan_normals, region);
  };

  SymmetryReport report;
  report.whole_body_before = score(-1);
  std::vector<double> before(kNumRegions);
  for (int r = 0; r < kNumRegions; ++r) before[r] = score(r);

  // The midline maps onto itself under the left/right reflection, so a mirrored midline
  // means the whole map is mirrored (a swapped pair of limbs leaves it intact).
  if (before[kCentre] < 0.5) {
    swapThroughMirror(triples.mirror, triples.vertex_regions, std::vector<bool>(kNumRegions, true), template_to_scan);
    report.mirrored_whole_body = true;
    std::ostringstream fix;
    fix << std::fixed << std::setprecision(2) << "whole body mirrored (centre orientation " << before[kCentre] << ")";
    report.fixes.push_back(fix.str());
  }
  std::vector<std::string> actions(kNumRegions, "kept");
  for (int r : {kUpperLeft, kLowerLeft}) {
    const int m = mirrorRegion(r);
    if (score(r) >= reliable_score || score(m) >= reliable_score) continue;
    const Eigen::VectorXi unswapped = template_to_scan;
    std::vector<bool> pair(kNumRegions, false);
    pair[r] = pair[m] = true;
    swapThroughMirror(triples.mirror, triples.vertex_regions, pair, template_to_scan);
    if (score(r) >= reliable_score && score(m) >= reliable_score) {
      actions[r] = actions[m] = "swapped with its mirror";
      report.fixes.push_back(regionNames()[r] + " and " + regionNames()[m] + " swapped");
    } else {
      template_to_scan = unswapped;
    }
  }
  for (int r = 0; r < kNumRegions; ++r) {
    if (score(r) >= reliable_score) continue;
    for (Eigen::Index v = 0; v < num_template; ++v) {
      if (triples.vertex_regions[v] == r) template_to_scan[v] = -1;
    }
    actions[r] = "unreliable";
    report.fixes.push_back(regionNames()[r] + " marked unreliable");
  }
  report.whole_body_after = score(-1);
  for (int r = 0; r < kNumRegions; ++r) {
    RegionOrientation region;
    region.name = regionNames()[r];
    region.score_before = before[r];
    region.score_after = orientationScore(triples, template_to_scan, scan_vertices, scan_normals, r, &region.triples);
    region.action = actions[r];
    report.regions.push_back(region);
  }
  return report;
}

}  // namespace humanfit
