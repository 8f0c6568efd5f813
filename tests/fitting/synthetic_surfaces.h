#pragma once
// Synthetic scans with known normals for the normal-estimation tests and benchmark:
// sphere, open cylinder and cube samples, Gaussian noise, near-surface outliers and
// scattered outliers, and angle errors against the true normals; reference vertex normals
// of a mesh.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/core/statistics.h"

namespace humanfit::testing {

struct SyntheticScan {
  Points points;            // #P by 3
  Points true_normals;      // #P by 3 outward unit normals (of the surface point a sample came from)
  std::vector<char> clean;  // #P 1 for surface samples (noise only), 0 for outliers
  double size = 1.0;        // largest bounding-box extent of the surface
};

// Area-weighted vertex normals of a mesh (outward for a consistently wound closed mesh),
// written here independently of the library's, as a reference.
inline Points referenceVertexNormals(const TriangleMesh& mesh) {
  Points normals = Points::Zero(mesh.numVertices(), 3);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::RowVector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                             c = mesh.vertices.row(mesh.faces(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a);
    for (int corner = 0; corner < 3; ++corner) normals.row(mesh.faces(f, corner)) += area_normal;
  }
  normals.rowwise().normalize();
  return normals;
}

// n points on the unit sphere (Fibonacci spiral: even spacing), centred at centre.
inline SyntheticScan sampleSphere(int n, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  SyntheticScan scan{Points(n, 3), Points(n, 3), std::vector<char>(n, 1), 2.0};
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n;
    const double ring = std::sqrt(1.0 - y * y);
    const Eigen::Vector3d normal(ring * std::cos(golden * i), y, ring * std::sin(golden * i));
    scan.true_normals.row(i) = normal.transpose();
    scan.points.row(i) = (centre + normal).transpose();
  }
  return scan;
}

// n points uniformly on the side of a cylinder of radius 0.5 and height 2 along y.
inline SyntheticScan sampleCylinder(int n, unsigned seed = 3) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SyntheticScan scan{Points(n, 3), Points(n, 3), std::vector<char>(n, 1), 2.0};
  for (int i = 0; i < n; ++i) {
    const double angle = 2.0 * M_PI * unit(random);
    const Eigen::Vector3d normal(std::cos(angle), 0.0, std::sin(angle));
    scan.true_normals.row(i) = normal.transpose();
    scan.points.row(i) = (0.5 * normal + Eigen::Vector3d(0.0, 2.0 * unit(random) - 1.0, 0.0)).transpose();
  }
  return scan;
}

// n points uniformly on the surface of the unit cube [-0.5, 0.5]^3 (sharp edges).
inline SyntheticScan sampleCube(int n, unsigned seed = 4) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  SyntheticScan scan{Points(n, 3), Points(n, 3), std::vector<char>(n, 1), 1.0};
  for (int i = 0; i < n; ++i) {
    const int face = i % 6;
    const int axis = face / 2;
    const double side = face % 2 == 0 ? 0.5 : -0.5;
    Eigen::Vector3d point(unit(random), unit(random), unit(random));
    point[axis] = side;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[axis] = side > 0 ? 1.0 : -1.0;
    scan.points.row(i) = point.transpose();
    scan.true_normals.row(i) = normal.transpose();
  }
  return scan;
}

// Distance of a cube sample to the nearest edge of its face.
inline double distanceToCubeEdge(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  double distance = 1e300;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(normal[axis]) > 0.5) continue;
    distance = std::min(distance, 0.5 - std::abs(point[axis]));
  }
  return distance;
}

// Isotropic Gaussian noise of standard deviation fraction * size on every coordinate.
inline void addNoise(SyntheticScan& scan, double fraction, unsigned seed = 5) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, fraction * scan.size);
  for (Eigen::Index i = 0; i < scan.points.rows(); ++i) {
    for (int c = 0; c < 3; ++c) scan.points(i, c) += noise(random);
  }
}

// Turns `fraction` of the samples into near-surface outliers, displaced along the normal
// (either side) by 1% to 5% of the size, as scanners produce at depth edges.
inline void addNearSurfaceOutliers(SyntheticScan& scan, double fraction, unsigned seed = 6) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (Eigen::Index i = 0; i < scan.points.rows(); ++i) {
    if (unit(random) >= fraction) continue;
    const double offset = (0.01 + 0.04 * unit(random)) * scan.size * (unit(random) < 0.5 ? -1.0 : 1.0);
    scan.points.row(i) += offset * scan.true_normals.row(i);
    scan.clean[i] = 0;
  }
}

// Appends fraction * #P points uniform in the bounding box (true normal: +x, not clean).
inline void addScatteredOutliers(SyntheticScan& scan, double fraction, unsigned seed = 7) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::RowVector3d lower = scan.points.colwise().minCoeff();
  const Eigen::RowVector3d extent = scan.points.colwise().maxCoeff() - lower;
  const Eigen::Index old_size = scan.points.rows();
  const Eigen::Index added = static_cast<Eigen::Index>(fraction * old_size);
  scan.points.conservativeResize(old_size + added, 3);
  scan.true_normals.conservativeResize(old_size + added, 3);
  scan.clean.resize(old_size + added, 0);
  for (Eigen::Index i = old_size; i < old_size + added; ++i) {
    scan.points.row(i) = lower + Eigen::RowVector3d(unit(random), unit(random), unit(random)).cwiseProduct(extent);
    scan.true_normals.row(i) = Eigen::RowVector3d::UnitX();
  }
}

// Unoriented angle errors in degrees, acos |n . n_true|, over the clean samples.
inline std::vector<double> angleErrorsDegrees(const SyntheticScan& scan, const Points& normals) {
  std::vector<double> errors;
  for (Eigen::Index i = 0; i < scan.points.rows(); ++i) {
    if (!scan.clean[i]) continue;
    const double cosine = std::min(1.0, std::abs(normals.row(i).dot(scan.true_normals.row(i))));
    errors.push_back(std::acos(cosine) * 180.0 / M_PI);
  }
  return errors;
}

inline double mean(const std::vector<double>& values) {
  double total = 0.0;
  for (double v : values) total += v;
  return values.empty() ? 0.0 : total / values.size();
}

inline double percentile(std::vector<double> values, double p) { return values.empty() ? 0.0 : quantile(values, p); }

}  // namespace humanfit::testing
