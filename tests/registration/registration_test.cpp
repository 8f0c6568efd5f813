// The registration pipeline end to end on simulated scans of the default model (issue 6,
// "Tests that must pass"): a random plausible body, scanned by the virtual scanner into
// another connectivity (or a point cloud, or depth views), turned by a random rotation;
// the registered mesh (model topology) is compared vertex by vertex with the true body.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <random>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/loop_subdivision.h"
#include "humanfit/registration/registration.h"
#include "humanfit/registration/symmetry_check.h"
#include "test_support/default_model_test.h"
#include "test_support/registration_template.h"

namespace humanfit {
namespace {

const BodyModel& model() { return testing::defaultModel(); }

const RegistrationTemplate& registrationTemplate() { return testing::defaultRegistrationTemplate(); }

struct SimulatedScan {
  TriangleMesh scan;   // what the pipeline sees (rotated)
  Points truth;        // the true body's vertices, in the scan's frame
  VirtualScan source;  // the scanner's output before the rotation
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

using RegistrationTest = testing::DefaultModelTest;

TEST_F(RegistrationTest, RemeshedScanWithNoiseRegistersUnderFiveMillimetres) {
  const SimulatedScan simulated = simulate(11, remeshedScan(11));
  const RegistrationResult result = registerScan(registrationTemplate(), simulated.scan);
  const double fitted = meanVertexError(result.fitted, simulated.truth);
  const double registered = meanVertexError(result.registered, simulated.truth);
  std::printf("%sfitted %.2f mm, registered %.2f mm\n", result.summary().c_str(), 1000 * fitted, 1000 * registered);
  EXPECT_LT(registered, 0.005);
  EXPECT_LT(registered, fitted);
}

TEST_F(RegistrationTest, PointCloudScanRegistersUnderEightMillimetres) {
  VirtualScanOptions options;
  options.num_points = 10000;
  options.noise_mm = 2.0;
  options.seed = 12;
  const SimulatedScan simulated = simulate(12, options);
  const RegistrationResult result = registerScan(registrationTemplate(), simulated.scan);
  const double registered = meanVertexError(result.registered, simulated.truth);
  std::printf("%sregistered %.2f mm (fitted %.2f mm)\n", result.summary().c_str(), 1000 * registered,
              1000 * meanVertexError(result.fitted, simulated.truth));
  EXPECT_LT(registered, 0.008);
}

// A deep squat of the pose corpus (random shape and heading): far from the rest pose, it
// needs a start from the canonical poses (without them: 624 mm on bench_registration_poses'
// deep_squat-0, a case like this one).
TEST_F(RegistrationTest, ADeepSquatRegistersFromTheCanonicalStartsAndChecksOk) {
  CorpusOptions corpus;
  corpus.seed = 1;
  corpus.scan_points = 8000;
  corpus.kinds = {CorpusScanKind::Remesh};
  std::vector<CorpusPose> poses = wideRandomPoses(model(), 1, corpus.seed);
  poses.erase(std::remove_if(poses.begin(), poses.end(), [](const CorpusPose& p) { return p.family != "deep_squat"; }),
              poses.end());
  ASSERT_EQ(poses.size(), 1u);
  const CorpusCase squat = corpusCases(model(), poses, corpus).front();
  const VirtualScan scan = scanCorpusCase(model(), squat, corpus);
  TriangleMesh input = scan.mesh();
  input.normals.resize(0, 3);
  const RegistrationResult result = registerScan(registrationTemplate(), input);
  const Eigen::VectorXd errors = (result.registered.vertices - scan.surface.vertices).rowwise().norm();
  std::vector<double> sorted(errors.data(), errors.data() + errors.size());
  std::sort(sorted.begin(), sorted.end());
  std::printf("%sregistered %.2f mm, 95%% %.2f mm\n", result.summary().c_str(), 1000 * errors.mean(),
              1000 * sorted[sorted.size() * 95 / 100]);
  EXPECT_LT(errors.mean(), 0.005);
  EXPECT_LT(sorted[sorted.size() * 95 / 100], 0.015);
  EXPECT_EQ(result.check.status, RegistrationStatus::Ok) << result.check.oneLine();
  ASSERT_GE(result.hypotheses.size(), 12u);  // six poses facing both ways (and the map's start)
  for (std::size_t h = 1; h < result.hypotheses.size(); ++h) {
    EXPECT_LE(result.hypotheses[h - 1].score, result.hypotheses[h].score);
  }
}

// Registrations started on purpose from wrong fits (arms swapped, legs swapped, the body
// turned round) and kept there (a rigid-only fit, no limb search, no refinement) are
// flagged; the same from the right fit is ok. With the limb search, the arms-swapped start
// is mended: the left arm is turned up onto the scan's, the right one down.
TEST_F(RegistrationTest, TheSelfCheckFlagsRegistrationsStartedFromWrongFits) {
  const auto set = [](BodyParameters& body, const std::string& joint, const Eigen::Vector3d& value) {
    body.pose.segment<3>(3 * model().jointIndex(joint)) = value;
  };
  BodyParameters truth = BodyParameters::restPose(model());
  set(truth, "upperarm_l", {0.0, 0.0, 1.2});  // the left arm raised sideways
  set(truth, "thigh_r", {-0.9, 0.0, 0.0});    // the right thigh lifted forwards
  const VirtualScan scan = virtualScanOfBody(model(), truth, remeshedScan(51));
  TriangleMesh input = scan.mesh();
  input.normals.resize(0, 3);

  BodyParameters arms_swapped = BodyParameters::restPose(model());
  set(arms_swapped, "upperarm_r", {0.0, 0.0, -1.2});
  set(arms_swapped, "thigh_r", {-0.9, 0.0, 0.0});
  BodyParameters legs_swapped = BodyParameters::restPose(model());
  set(legs_swapped, "upperarm_l", {0.0, 0.0, 1.2});
  set(legs_swapped, "thigh_l", {-0.9, 0.0, 0.0});
  BodyParameters turned_round = truth;
  set(turned_round, "pelvis", {0.0, M_PI, 0.0});

  RegistrationOptions options;
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 6;
  rigid.refresh_every = 3;
  rigid.max_points = 2000;
  options.chamfer_fit.stages = {rigid};
  options.refine = false;
  options.limb_search = false;
  const auto check = [&](const BodyParameters& start) {
    options.initial_fit = start;
    return registerScan(registrationTemplate(), input, options).check;
  };
  const SelfCheck right = check(truth);
  EXPECT_EQ(right.status, RegistrationStatus::Ok) << right.oneLine();
  for (const auto& [name, start] : {std::pair<std::string, BodyParameters>{"arms swapped", arms_swapped},
                                    {"legs swapped", legs_swapped},
                                    {"turned round", turned_round}}) {
    const SelfCheck wrong = check(start);
    EXPECT_NE(wrong.status, RegistrationStatus::Ok) << name;
    EXPECT_GT(wrong.measures.unexplained_scan_fraction, 0.03) << name << ": " << wrong.oneLine();
    std::printf("%s: %s\n", name.c_str(), wrong.oneLine().c_str());
  }

  options.limb_search = true;
  options.initial_fit = arms_swapped;
  const RegistrationResult mended = registerScan(registrationTemplate(), input, options);
  EXPECT_EQ(mended.check.status, RegistrationStatus::Ok) << mended.check.oneLine();
  EXPECT_THAT(mended.chosen_start, ::testing::ContainsRegex("upperarm_[lr] "));  // an arm's candidate won
  const double error = (mended.fitted.vertices - scan.surface.vertices).rowwise().norm().mean();
  std::printf("arms swapped, limb search: %s, start %s, mean vertex error %.1f mm\n", mended.check.oneLine().c_str(),
              mended.chosen_start.c_str(), 1000 * error);
  EXPECT_LT(error, 0.02);
}

// On two threads the spectral stage runs beside the canonical starts' coarse fits and the
// full fits run at once, one per thread; the ranking and the fits are those of one thread,
// bit for bit. The progress calls come one at a time, the full fits' fractions rising to 1.
TEST_F(RegistrationTest, WorkAtOnceGivesTheResultsOfOneThread) {
  VirtualScanOptions scan_options;
  scan_options.num_points = 3000;
  scan_options.noise_mm = 2.0;
  scan_options.seed = 23;
  const TriangleMesh scan = simulate(23, scan_options).scan;
  RegistrationOptions options;
  options.full_fits = 3;
  options.full_fit_margin = 1e9;
  for (FitStageOptions& stage : options.chamfer_fit.stages) stage.iterations = std::min(stage.iterations, 12);
  options.retry_fits = 0;
  options.limb_search = false;
  options.refine = false;
  options.num_threads = 1;
  const RegistrationResult one_thread = registerScan(registrationTemplate(), scan, options);

  options.num_threads = 2;
  std::atomic<int> inside{0};
  bool overlapped = false;
  std::vector<double> fractions;
  const RegistrationResult two_threads =
      registerScan(registrationTemplate(), scan, options, [&](const std::string& stage, double fraction) {
        if (inside.fetch_add(1) != 0) overlapped = true;
        if (stage == "chamfer fit: 3 starts, 2 at once") fractions.push_back(fraction);
        inside.fetch_sub(1);
      });
  EXPECT_FALSE(overlapped);
  ASSERT_FALSE(fractions.empty());
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);

  const auto fitDetail = [](const RegistrationResult& result) {
    for (const StageTiming& stage : result.stages) {
      if (stage.name == "chamfer fit") return stage.detail;
    }
    return std::string("no chamfer fit stage");
  };
  EXPECT_EQ(fitDetail(one_thread), fitDetail(two_threads));
  EXPECT_THAT(fitDetail(two_threads), ::testing::MatchesRegex("start: .*; start: .*; start: .*; kept .*"));
  ASSERT_EQ(one_thread.hypotheses.size(), two_threads.hypotheses.size());
  EXPECT_TRUE(std::any_of(one_thread.hypotheses.begin(), one_thread.hypotheses.end(),
                          [](const StartHypothesis& h) { return h.name == "spectral"; }));
  for (std::size_t h = 0; h < one_thread.hypotheses.size(); ++h) {
    EXPECT_EQ(one_thread.hypotheses[h].name, two_threads.hypotheses[h].name);
    EXPECT_EQ(one_thread.hypotheses[h].score, two_threads.hypotheses[h].score);
  }
  EXPECT_EQ(one_thread.chosen_start, two_threads.chosen_start);
  EXPECT_EQ(one_thread.score, two_threads.score);
  EXPECT_TRUE(one_thread.registered.vertices == two_threads.registered.vertices);
}

TEST_F(RegistrationTest, RefusesFitCountsThatCannotWork) {
  const TriangleMesh scan = simulate(19, remeshedScan(19), false).scan;
  for (const auto& [full_fits, retry_fits] : {std::pair<int, int>{0, 2}, {2, -1}}) {
    RegistrationOptions options;
    options.full_fits = full_fits;
    options.retry_fits = retry_fits;
    try {
      registerScan(registrationTemplate(), scan, options);
      FAIL() << "expected an error for full_fits " << full_fits << ", retry_fits " << retry_fits;
    } catch (const Error& error) {
      EXPECT_THAT(error.what(), ::testing::HasSubstr("full_fits must be >= 1 and retry_fits >= 0"));
    }
  }
}

TEST_F(RegistrationTest, GivenLandmarksReplaceTheSpectralStage) {
  const SimulatedScan simulated = simulate(18, remeshedScan(18));
  RegistrationOptions options;
  const Extremities& ordered = registrationTemplate().extremities();
  for (int vertex :
       {ordered.head, ordered.hands[0], ordered.hands[1], ordered.feet[0], ordered.feet[1], 0, 5000, 9000}) {
    options.landmarks[vertex] = simulated.truth.row(vertex).transpose();
  }
  const RegistrationResult result = registerScan(registrationTemplate(), simulated.scan, options);
  const double registered = meanVertexError(result.registered, simulated.truth);
  std::printf("%sregistered %.2f mm\n", result.summary().c_str(), 1000 * registered);
  EXPECT_FALSE(result.spectral.has_value());
  EXPECT_EQ(result.chosen_start, "landmarks");
  EXPECT_LT(registered, 0.005);
}

TEST_F(RegistrationTest, SubdividedRefinementFollowsTheScanCloserThanTheTemplateCan) {
  VirtualScanOptions options = remeshedScan(19);
  options.remesh_vertices = 20000;
  options.noise_mm = 0.5;
  const SimulatedScan simulated = simulate(19, options, false);
  // Both start from the true body: this is about the refinement, not the fit.
  RegistrationOptions coarse;
  coarse.refinement.rounds = 4;
  coarse.initial_fit = simulated.source.parameters;
  RegistrationOptions fine = coarse;
  fine.subdivision_levels = 1;
  const RegistrationResult without = registerScan(registrationTemplate(), simulated.scan, coarse);
  const RegistrationResult with = registerScan(registrationTemplate(), simulated.scan, fine);
  std::printf("scan to registered: %.3f mm on the template, %.3f mm subdivided\n",
              1000 * without.registered_distances.mean, 1000 * with.registered_distances.mean);
  EXPECT_EQ(with.registered.numVertices(), loopSubdivide(registrationTemplate().mesh()).numVertices());
  EXPECT_LT(with.registered_distances.mean, without.registered_distances.mean);
}

// "Seen" true vertices: within 1 cm of a scan point (the depth views miss the sides they
// do not face and the holes).
TEST_F(RegistrationTest, FourViewDepthScanWithHolesRegistersUnderOneCentimetreOnTheSeenSurface) {
  VirtualScanOptions options;
  options.mode = ScanMode::DepthViews;
  options.num_views = 4;
  options.image_width = 320;
  options.image_height = 240;
  options.num_holes = 4;
  options.noise_mm = 2.0;
  options.seed = 13;
  const SimulatedScan simulated = simulate(13, options);
  const RegistrationResult result = registerScan(registrationTemplate(), simulated.scan);
  const std::vector<int> seen_vertices = simulated.source.seenSurfaceVertices();
  const int seen = static_cast<int>(seen_vertices.size());
  double error = 0;
  for (int v : seen_vertices) error += (result.registered.vertices.row(v) - simulated.truth.row(v)).norm();
  error /= seen;
  std::printf("%s%d of %d vertices seen; registered %.2f mm on them\n", result.summary().c_str(), seen,
              static_cast<int>(simulated.truth.rows()), 1000 * error);
  EXPECT_GT(seen, simulated.truth.rows() / 2);
  EXPECT_LT(error, 0.01);
}

// The rest-template position of each scan point according to the registration (closest
// point on the registered mesh, same faces as the template) and according to the truth.
struct ImpliedCorrespondences {
  Points registered;  // #P by 3
  Points truth;       // #P by 3
};

ImpliedCorrespondences impliedCorrespondences(const SimulatedScan& simulated, const RegistrationResult& result) {
  const Points& rest = model().template_vertices;
  const MeshClosestPoint closest(result.registered);
  std::vector<SurfacePoint> hits;
  closest.closestAll(simulated.scan.vertices, hits);
  ImpliedCorrespondences implied;
  implied.registered.resize(simulated.scan.vertices.rows(), 3);
  implied.truth.resize(simulated.scan.vertices.rows(), 3);
  for (Eigen::Index i = 0; i < simulated.scan.vertices.rows(); ++i) {
    implied.registered.row(i).setZero();
    implied.truth.row(i).setZero();
    const int truth_face = simulated.source.source_faces[i];
    for (int c = 0; c < 3; ++c) {
      implied.registered.row(i) += hits[i].barycentric[c] * rest.row(model().faces(hits[i].face, c));
      implied.truth.row(i) += simulated.source.source_barycentric(i, c) * rest.row(model().faces(truth_face, c));
    }
  }
  return implied;
}

TEST_F(RegistrationTest, TwoPosesOfOneBodyImplyTheSameCorrespondences) {
  VirtualScanOptions options_a = remeshedScan(14), options_b = remeshedScan(15);
  const BodyParameters body_a = randomPlausibleBody(model(), 14);
  BodyParameters body_b = randomPlausibleBody(model(), 15);
  body_b.shape = body_a.shape;  // the same person in another pose
  SimulatedScan a, b;
  a.source = virtualScanOfBody(model(), body_a, options_a);
  b.source = virtualScanOfBody(model(), body_b, options_b);
  for (SimulatedScan* s : {&a, &b}) {
    s->scan = s->source.mesh();
    s->scan.normals.resize(0, 3);
    s->truth = s->source.surface.vertices;
  }
  const ImpliedCorrespondences implied_a = impliedCorrespondences(a, registerScan(registrationTemplate(), a.scan));
  const ImpliedCorrespondences implied_b = impliedCorrespondences(b, registerScan(registrationTemplate(), b.scan));
  // For each template vertex, the scan point of A and of B whose true rest point is
  // nearest to it: the template points the registrations matched them to should agree.
  const KdTree truth_a(implied_a.truth), truth_b(implied_b.truth);
  double disagreement = 0;
  const Points& rest = model().template_vertices;
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const Eigen::Vector3d point = rest.row(v).transpose();
    const int i = truth_a.nearest(point), j = truth_b.nearest(point);
    disagreement += (implied_a.registered.row(i) - implied_b.registered.row(j)).norm();
  }
  disagreement /= rest.rows();
  std::printf("mean distance between the template points matched to the same true point: %.2f mm\n",
              1000 * disagreement);
  EXPECT_LT(disagreement, 0.02);
}

// The symmetry check on a map with known truth: the template's own posed mesh (same
// vertices, so the true map is the identity) with the arms' map swapped, and with the
// whole map mirrored.
using SymmetryCheckTest = testing::DefaultModelTest;

TEST_F(SymmetryCheckTest, DetectsAndFixesSwappedArmsAndAMirroredBody) {
  const OrientationTriples& triples = registrationTemplate().triples();
  const TriangleMesh posed = posedMesh(model(), randomPlausibleBody(model(), 16));
  const Points normals = vertexNormals(posed.vertices, posed.faces);
  const int count = model().numVertices();
  const auto fractionCorrect = [&](const Eigen::VectorXi& map) {
    int correct = 0;
    for (int v = 0; v < count; ++v) correct += map[v] == v;
    return static_cast<double>(correct) / count;
  };
  const std::vector<std::string>& names = regionNames();
  const int upper_left = static_cast<int>(std::find(names.begin(), names.end(), "upper left") - names.begin());
  const int upper_right = static_cast<int>(std::find(names.begin(), names.end(), "upper right") - names.begin());

  Eigen::VectorXi swapped_arms(count);
  for (int v = 0; v < count; ++v) {
    const int region = triples.vertex_regions[v];
    swapped_arms[v] = region == upper_left || region == upper_right ? triples.mirror[v] : v;
  }
  const SymmetryReport arms = checkAndFixSymmetry(triples, posed.vertices, normals, swapped_arms);
  std::printf("swapped arms: %s\n", arms.oneLine().c_str());
  EXPECT_FALSE(arms.mirrored_whole_body);
  EXPECT_THAT(arms.fixes, ::testing::Contains(::testing::HasSubstr("upper left and upper right swapped")));
  EXPECT_GT(fractionCorrect(swapped_arms), 0.99);

  Eigen::VectorXi mirrored(count);
  for (int v = 0; v < count; ++v) mirrored[v] = triples.mirror[v];
  const SymmetryReport whole = checkAndFixSymmetry(triples, posed.vertices, normals, mirrored);
  std::printf("mirrored body: %s\n", whole.oneLine().c_str());
  EXPECT_TRUE(whole.mirrored_whole_body);
  EXPECT_LT(whole.whole_body_before, 0.1);
  EXPECT_GT(whole.whole_body_after, 0.9);
  EXPECT_GT(fractionCorrect(mirrored), 0.99);
}

// The spectral stage given the scan's hands and feet in the wrong order (left and right
// swapped) still maps the template's left hand to the scan's left hand.
TEST_F(SymmetryCheckTest, SpectralStageResolvesSwappedHandAndFootLabels) {
  const SimulatedScan simulated = simulate(17, remeshedScan(17));
  const PreparedScan prepared = preprocessScan(simulated.scan, registrationTemplate().mesh());
  const ExtremityResult found = scanExtremities(prepared);
  const RegistrationTemplate& shared = registrationTemplate();
  const Extremities& ordered = shared.extremities();
  const Points working_truth = [&] {
    // The true body's vertex nearest each working vertex tells which side it is on.
    Points truth(prepared.working.numVertices(), 3);
    const KdTree tree(simulated.truth);
    for (int w = 0; w < prepared.working.numVertices(); ++w) {
      truth.row(w) = model().template_vertices.row(tree.nearest(prepared.working.vertices.row(w).transpose()));
    }
    return truth;
  }();
  for (bool swap : {false, true}) {
    Extremities given = found.extremities;
    if (swap) {
      std::swap(given.hands[0], given.hands[1]);
      std::swap(given.feet[0], given.feet[1]);
    }
    const SpectralCorrespondences map = spectralStage(shared, prepared, given);
    // Template left hand (+x at rest) -> a scan vertex whose true rest position is at +x.
    const KdTree mesh_to_working(prepared.working.vertices);
    const auto restX = [&](int template_vertex) {
      const int scan_vertex = map.template_to_scan[template_vertex];
      return working_truth(mesh_to_working.nearest(prepared.mesh.vertices.row(scan_vertex).transpose()), 0);
    };
    std::printf("swap %d: %s\n", swap, map.oneLine().c_str());
    EXPECT_GT(restX(ordered.hands[0]), 0.2);
    EXPECT_LT(restX(ordered.hands[1]), -0.2);
    EXPECT_GT(restX(ordered.feet[0]), 0.0);
    EXPECT_LT(restX(ordered.feet[1]), 0.0);
  }
}

}  // namespace
}  // namespace humanfit
