#include "aabb_tree.h"

#include <humanfit/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace humanfit {
namespace internal {
namespace {

// Faces per leaf: 8, the fastest of 2, 4, 8 and 16 for queries near a body-sized surface
// (docs/performance.md), and faster to build than smaller leaves.
constexpr int kLeafSize = 8;
// Deep enough for any tree built by median split (depth <= log2(#F) + 1).
constexpr int kMaxStack = 64;

double squaredDistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  double sum = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double below = lower[axis] - p[axis];
    const double above = p[axis] - upper[axis];
    const double gap = std::max(0.0, std::max(below, above));
    sum += gap * gap;
  }
  return sum;
}

// Entry distance of the ray origin + t direction into the box, clipped to [0, max_t];
// infinity when the ray misses the box within that range (the slab test).
double rayEntryDistance(const Eigen::Vector3d& origin, const Eigen::Vector3d& inverse_direction,
                        const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double max_t) {
  double t_near = 0.0;
  double t_far = max_t;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::isinf(inverse_direction[axis])) {  // parallel to this slab
      if (origin[axis] < lower[axis] || origin[axis] > upper[axis]) {
        return std::numeric_limits<double>::infinity();
      }
      continue;
    }
    double t0 = (lower[axis] - origin[axis]) * inverse_direction[axis];
    double t1 = (upper[axis] - origin[axis]) * inverse_direction[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return std::numeric_limits<double>::infinity();
  }
  return t_near;
}

double surfaceArea(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  const Eigen::Vector3d extent = upper - lower;
  return 2.0 * (extent.x() * extent.y() + extent.y() * extent.z() + extent.z() * extent.x());
}

}  // namespace

void AabbTree::build(const Points& vertices, const Triangles& faces) {
  faces_ = faces;
  const int num_faces = static_cast<int>(faces.rows());
  std::vector<Eigen::Vector3d> lower(num_faces), upper(num_faces), centre(num_faces);
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
    lower[f] = a.cwiseMin(b).cwiseMin(c);
    upper[f] = a.cwiseMax(b).cwiseMax(c);
    centre[f] = 0.5 * (lower[f] + upper[f]);
  }
  face_order_.resize(num_faces);
  std::iota(face_order_.begin(), face_order_.end(), 0);
  nodes_.clear();
  nodes_.reserve(2 * (num_faces / kLeafSize + 1));
  nodes_.emplace_back();
  buildNode(0, 0, num_faces, lower, upper, centre);
  gatherCorners(vertices);
}

void AabbTree::buildNode(int node, int begin, int end, const std::vector<Eigen::Vector3d>& lower,
                         const std::vector<Eigen::Vector3d>& upper, const std::vector<Eigen::Vector3d>& centre) {
  Eigen::Vector3d box_lower = lower[face_order_[begin]];
  Eigen::Vector3d box_upper = upper[face_order_[begin]];
  Eigen::Vector3d centre_lower = centre[face_order_[begin]];
  Eigen::Vector3d centre_upper = centre_lower;
  for (int i = begin + 1; i < end; ++i) {
    const int f = face_order_[i];
    box_lower = box_lower.cwiseMin(lower[f]);
    box_upper = box_upper.cwiseMax(upper[f]);
    centre_lower = centre_lower.cwiseMin(centre[f]);
    centre_upper = centre_upper.cwiseMax(centre[f]);
  }
  nodes_[node].lower = box_lower;
  nodes_[node].upper = box_upper;
  if (end - begin <= kLeafSize) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  int axis = 0;
  (centre_upper - centre_lower).maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(face_order_.begin() + begin, face_order_.begin() + middle, face_order_.begin() + end,
                   [&](int f, int g) { return centre[f][axis] < centre[g][axis]; });
  const int left = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].first = left;
  nodes_[node].count = 0;
  buildNode(left, begin, middle, lower, upper, centre);
  buildNode(left + 1, middle, end, lower, upper, centre);
}

void AabbTree::gatherCorners(const Points& vertices) {
  corners_.resize(face_order_.size());
  for (size_t i = 0; i < face_order_.size(); ++i) {
    const int f = face_order_[i];
    corners_[i].a = vertices.row(faces_(f, 0)).transpose();
    corners_[i].b = vertices.row(faces_(f, 1)).transpose();
    corners_[i].c = vertices.row(faces_(f, 2)).transpose();
  }
}

void AabbTree::fitLeaf(Node& node) const {
  node.lower = corners_[node.first].a;
  node.upper = corners_[node.first].a;
  for (int i = node.first; i < node.first + node.count; ++i) {
    const Corners& corners = corners_[i];
    node.lower = node.lower.cwiseMin(corners.a).cwiseMin(corners.b).cwiseMin(corners.c);
    node.upper = node.upper.cwiseMax(corners.a).cwiseMax(corners.b).cwiseMax(corners.c);
  }
}

void AabbTree::refit(const Points& vertices) {
  gatherCorners(vertices);
  // Children come after their parent, so walking backwards fits children first.
  for (int n = static_cast<int>(nodes_.size()) - 1; n >= 0; --n) {
    Node& node = nodes_[n];
    if (node.count > 0) {
      fitLeaf(node);
    } else {
      const Node& left = nodes_[node.first];
      const Node& right = nodes_[node.first + 1];
      node.lower = left.lower.cwiseMin(right.lower);
      node.upper = left.upper.cwiseMax(right.upper);
    }
  }
}

double AabbTree::looseness() const {
  const double root_area = surfaceArea(nodes_[0].lower, nodes_[0].upper);
  if (!(root_area > 0.0)) return 1.0;  // a flat or point-like mesh: nothing to compare
  double total = 0.0;
  for (const Node& node : nodes_) total += surfaceArea(node.lower, node.upper);
  return total / root_area;
}

SurfacePoint AabbTree::closest(const Eigen::Vector3d& query) const {
  struct Entry {
    int node;
    double squared_distance;  // from query to the node's box
  };
  Entry stack[kMaxStack];
  int top = 0;
  stack[top++] = {0, squaredDistanceToBox(query, nodes_[0].lower, nodes_[0].upper)};

  SurfacePoint best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  int best_leaf_index = -1;
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.squared_distance >= best.squared_distance) continue;
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        Eigen::Vector3d barycentric;
        const Corners& corners = corners_[i];
        const Eigen::Vector3d point = closestPointOnTriangle(query, corners.a, corners.b, corners.c, &barycentric);
        const double squared_distance = (point - query).squaredNorm();
        if (squared_distance < best.squared_distance) {
          best.squared_distance = squared_distance;
          best.point = point;
          best.barycentric = barycentric;
          best_leaf_index = i;
        }
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    int near_child = node.first;
    int far_child = node.first + 1;
    double near_distance = squaredDistanceToBox(query, nodes_[near_child].lower, nodes_[near_child].upper);
    double far_distance = squaredDistanceToBox(query, nodes_[far_child].lower, nodes_[far_child].upper);
    if (far_distance < near_distance) {
      std::swap(near_child, far_child);
      std::swap(near_distance, far_distance);
    }
    if (far_distance < best.squared_distance) stack[top++] = {far_child, far_distance};
    if (near_distance < best.squared_distance) stack[top++] = {near_child, near_distance};
  }
  if (best_leaf_index < 0) {
    // Only reachable when squared distances overflow to infinity.
    throw Error(
        "MeshClosestPoint: the squared distance from the query to the mesh overflows; "
        "coordinates must be well below 1e150");
  }
  best.face = face_order_[best_leaf_index];
  return best;
}

RayHit AabbTree::firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_distance) const {
  struct Entry {
    int node;
    double entry_distance;  // where the ray enters the node's box
  };
  const Eigen::Vector3d inverse_direction = direction.cwiseInverse();
  Entry stack[kMaxStack];
  int top = 0;
  RayHit best;
  best.distance = max_distance;
  const double root_entry = rayEntryDistance(origin, inverse_direction, nodes_[0].lower, nodes_[0].upper, max_distance);
  if (std::isfinite(root_entry)) stack[top++] = {0, root_entry};
  int best_leaf_index = -1;
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.entry_distance > best.distance) continue;
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Corners& corners = corners_[i];
        double t = 0.0;
        Eigen::Vector3d barycentric;
        if (rayTriangleIntersection(origin, direction, corners.a, corners.b, corners.c, t, barycentric) &&
            t <= best.distance) {
          best.distance = t;
          best.barycentric = barycentric;
          best_leaf_index = i;
        }
      }
      continue;
    }
    // Visit the child the ray enters first: push it last.
    int near_child = node.first;
    int far_child = node.first + 1;
    double near_entry =
        rayEntryDistance(origin, inverse_direction, nodes_[near_child].lower, nodes_[near_child].upper, best.distance);
    double far_entry =
        rayEntryDistance(origin, inverse_direction, nodes_[far_child].lower, nodes_[far_child].upper, best.distance);
    if (far_entry < near_entry) {
      std::swap(near_child, far_child);
      std::swap(near_entry, far_entry);
    }
    if (std::isfinite(far_entry)) stack[top++] = {far_child, far_entry};
    if (std::isfinite(near_entry)) stack[top++] = {near_child, near_entry};
  }
  if (best_leaf_index < 0) return RayHit();
  best.face = face_order_[best_leaf_index];
  best.point = origin + best.distance * direction;
  return best;
}

}  // namespace internal
}  // namespace humanfit
