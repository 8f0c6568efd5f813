// spectralCorrespondences (spectral_initialisation.h) on the default template matched to
// itself with its hands and feet given the wrong way round: the labelling is put right,
// the map is the identity up to a few centimetres; and its input checks.
#include "humanfit/registration/spectral_initialisation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <vector>

#include "humanfit/core/mesh_normals.h"
#include "humanfit/registration/registration.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/registration_template.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

using testing::defaultRegistrationTemplate;

ExtremityVertices landmarksOf(const Extremities& e) { return {e.head, e.hands[0], e.hands[1], e.feet[0], e.feet[1]}; }

// The template as its own scan: mesh, normals, ordered landmarks, and as the scan's
// spectral shape the template's own (its cached eigenbasis saves computing it twice). Built
// in SetUp, once the default model is known to be there.
struct TemplateAsScan {
  const RegistrationTemplate& shared = defaultRegistrationTemplate();
  const TriangleMesh& mesh = shared.mesh();
  const Points normals = vertexNormals(mesh.vertices, mesh.faces);
  SpectralShape& scan_shape = shared.spectralShape();
  const ExtremityVertices ordered = landmarksOf(shared.extremities());
};

class SpectralInitialisation : public testing::DefaultModelTest {
 protected:
  void SetUp() override {
    DefaultModelTest::SetUp();
    if (!IsSkipped() && !HasFailure()) template_as_scan_ = std::make_unique<TemplateAsScan>();
  }
  std::unique_ptr<TemplateAsScan> template_as_scan_;
};

TEST_F(SpectralInitialisation, TheTemplateMatchedToItselfWithSwappedLabelsIsRelabelledAndNearTheIdentity) {
  const RegistrationTemplate& shared = template_as_scan_->shared;
  const TriangleMesh& mesh = template_as_scan_->mesh;
  const Points& normals = template_as_scan_->normals;
  SpectralShape& scan_shape = template_as_scan_->scan_shape;
  const ExtremityVertices& ordered = template_as_scan_->ordered;
  ExtremityVertices swapped = ordered;
  std::swap(swapped[1], swapped[2]);
  std::swap(swapped[3], swapped[4]);
  const SpectralCorrespondences map =
      spectralCorrespondences(shared.triples(), shared.spectralShape(), scan_shape, normals, ordered, swapped);
  std::printf("%s\n", map.oneLine().c_str());
  // Relabelled as (head, left hand, right hand, left foot, right foot): the template's own.
  EXPECT_EQ(map.scan_landmarks, ordered);
  ASSERT_EQ(map.template_to_scan.size(), mesh.numVertices());
  int mapped = 0, within = 0;
  double sum = 0.0;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const int w = map.template_to_scan[v];
    if (w < 0) continue;
    ASSERT_LT(w, mesh.numVertices());
    ++mapped;
    const double distance = (mesh.vertices.row(v) - mesh.vertices.row(w)).norm();
    sum += distance;
    within += distance < 0.03;
  }
  std::printf("%d of %d mapped, mean distance %.1f mm, %d within 3 cm\n", mapped, mesh.numVertices(),
              1000 * sum / mapped, within);
  // Measured: every vertex mapped, onto itself (mean 0.0 mm); a mirrored or shifted map is
  // centimetres off.
  EXPECT_EQ(mapped, mesh.numVertices());
  EXPECT_LT(sum / mapped, 0.001);
  EXPECT_EQ(within, mapped);
  // The labelling undoing both swaps (3) is chosen by its map's energy, which stands out
  // (measured 1.15, 5.39, 5.74, 0.00), as does its orientation score (0.47, 0.79, 0.50, 1.00).
  std::array<double, 4> energies = map.labelling_energies;
  EXPECT_EQ(std::min_element(energies.begin(), energies.end()) - energies.begin(), 3);
  std::sort(energies.begin(), energies.end());
  EXPECT_LT(energies[0], 0.1 * energies[1]);
  std::array<double, 4> scores = map.labelling_scores;
  std::sort(scores.begin(), scores.end());
  EXPECT_GT(scores[3], 0.9);
  EXPECT_LT(scores[2], scores[3] - 0.2);
}

TEST_F(SpectralInitialisation, RefusesLandmarksOutOfRangeAndMismatchedSizes) {
  const RegistrationTemplate& shared = template_as_scan_->shared;
  const TriangleMesh& mesh = template_as_scan_->mesh;
  const Points& normals = template_as_scan_->normals;
  SpectralShape& scan_shape = template_as_scan_->scan_shape;
  const ExtremityVertices& ordered = template_as_scan_->ordered;
  ExtremityVertices bad = ordered;
  bad[3] = mesh.numVertices();
  const std::string n = std::to_string(mesh.numVertices());
  EXPECT_EQ(testing::errorMessage([&] {
              spectralCorrespondences(shared.triples(), shared.spectralShape(), scan_shape, normals, bad, ordered);
            }),
            "spectralCorrespondences: template landmark 3 is vertex " + n + "; the shape has " + n + " vertices");
  bad = ordered;
  bad[0] = -1;
  EXPECT_EQ(testing::errorMessage([&] {
              spectralCorrespondences(shared.triples(), shared.spectralShape(), scan_shape, normals, ordered, bad);
            }),
            "spectralCorrespondences: scan landmark 0 is vertex -1; the shape has " + n + " vertices");
  EXPECT_EQ(testing::errorMessage([&] {
              spectralCorrespondences(shared.triples(), shared.spectralShape(), scan_shape, normals.topRows(10),
                                      ordered, ordered);
            }),
            "spectralCorrespondences: 10 normals for a scan shape of " + n + " vertices");
  // Triples made for another template size.
  OrientationTriples other = shared.triples();
  other.vertex_regions.conservativeResize(100);
  EXPECT_THAT(testing::errorMessage([&] {
                spectralCorrespondences(other, shared.spectralShape(), scan_shape, normals, ordered, ordered);
              }),
              HasSubstr("the template shape has " + n + " vertices, the orientation triples were made for 100"));
}

}  // namespace
}  // namespace humanfit
