#pragma once
// Test scans: points drawn uniformly from a triangle mesh's surface (area-weighted
// triangles, uniform barycentrics), with the face and barycentrics each came from.
// Stands in for the virtual scanner until that exists.

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit::testing {

struct SurfaceSamples {
  Points points;                     // #S by 3
  Points normals;                    // #S by 3, the faces' unit normals (outward for a CCW mesh)
  std::vector<int> faces;            // #S source faces
  std::vector<Eigen::Vector3d> barycentrics;  // #S
};

// `count` points on `mesh` from a std::mt19937 seeded with `seed`.
inline SurfaceSamples sampleSurfaceUniformly(const TriangleMesh& mesh, int count, unsigned seed) {
  std::vector<double> areas(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    areas[f] = 0.5 * (b - a).cross(c - a).norm();
  }
  std::mt19937 generator(seed);
  std::discrete_distribution<int> pick_face(areas.begin(), areas.end());
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  SurfaceSamples samples;
  samples.points.resize(count, 3);
  samples.normals.resize(count, 3);
  for (int s = 0; s < count; ++s) {
    const int f = pick_face(generator);
    double u = uniform(generator), v = uniform(generator);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Eigen::Vector3d weights(1.0 - u - v, u, v);
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    samples.points.row(s) = (weights[0] * a + weights[1] * b + weights[2] * c).transpose();
    samples.normals.row(s) = (b - a).cross(c - a).normalized().transpose();
    samples.faces.push_back(f);
    samples.barycentrics.push_back(weights);
  }
  return samples;
}

}  // namespace humanfit::testing
