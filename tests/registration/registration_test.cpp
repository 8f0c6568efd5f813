// The registration pipeline end to end on simulated scans of the default model (issue 6,
// "Tests that must pass"): a random plausible body, scanned by the virtual scanner into
// another connectivity (or a point cloud, or depth views), turned by a random rotation;
// the registered mesh (model topology) is compared vertex by vertex with the true body.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/registration.h"

namespace humanfit {
namespace {

const BodyModel& model() {
  static const BodyModel loaded = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return loaded;
}

const RegistrationTemplate& registrationTemplate() {
  static const RegistrationTemplate shared(model());
  return shared;
}

struct SimulatedScan {
  TriangleMesh scan;    // what the pipeline sees (rotated)
  Points truth;         // the true body's vertices, in the scan's frame
  VirtualScan source;   // the scanner's output before the rotation
};

Eigen::Matrix3d randomRotation(uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(random), normal(random), normal(random), normal(random));
  return q.normalized().toRotationMatrix();
}

SimulatedScan simulate(uint64_t seed, const VirtualScanOptions& options, bool rotate = true) {
  SimulatedScan result;
  const BodyParameters body = randomPlausibleBody(model(), seed);
  result.source = virtualScanOfBody(model(), body, options);
  const Eigen::Matrix3d rotation = rotate ? randomRotation(seed + 100) : Eigen::Matrix3d::Identity();
  result.scan.vertices = result.source.cloud.points * rotation.transpose();
  result.scan.faces = result.source.faces;
  result.truth = result.source.surface.vertices * rotation.transpose();
  return result;
}

double meanVertexError(const TriangleMesh& mesh, const Points& truth) {
  return (mesh.vertices - truth).rowwise().norm().mean();
}

VirtualScanOptions remeshedScan(uint64_t seed) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 8000;
  options.noise_mm = 2.0;
  options.seed = seed;
  return options;
}

TEST(RegistrationTest, RemeshedScanWithNoiseRegistersUnderFiveMillimetres) {
  const SimulatedScan simulated = simulate(11, remeshedScan(11));
  const RegistrationResult result = registerScan(registrationTemplate(), simulated.scan);
  const double fitted = meanVertexError(result.fitted, simulated.truth);
  const double registered = meanVertexError(result.registered, simulated.truth);
  std::printf("%sfitted %.2f mm, registered %.2f mm\n", result.summary().c_str(), 1000 * fitted, 1000 * registered);
  EXPECT_LT(registered, 0.005);
  EXPECT_LT(registered, fitted);
}

}  // namespace
}  // namespace humanfit
