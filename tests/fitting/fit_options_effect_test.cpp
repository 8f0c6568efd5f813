// Every FitOptions field that `humanfit fit --config` can set changes the fit: a short fit
// of a small scan with the field changed from its default gives another result than the
// same fit with the defaults (the fitted parameters, or the isolated-point count or a
// stage's detail). Fields that act only in a mode (the outlier and partial keys, the
// fingers stage's point count, a term's loss_sigma under a robust loss) are changed with
// that mode on in both fits. tests/apps/config_keys_test.cpp shows that each config key reaches its field.
//
// num_threads is the one field left out: by design the result does not depend on it
// (fitter_test.cpp checks that repeated fits are identical, batch_determinism across
// thread counts).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

// 2000 surface points of a random body with true normals, 2 mm noise and 5% outliers, and
// two landmarks at true vertex positions. Body and scanner seed 2: a scan on which the
// alignment trials (alignment_trial_points) pick the other of the two facings than the
// alignment's own score does, so that field changes the fit too.
const FitInput& smallScan() {
  static const FitInput input = [] {
    const BodyParameters truth = randomPlausibleBody(defaultModel(), 2);
    VirtualScanOptions options;
    options.num_points = 2000;
    options.noise_mm = 2.0;
    options.outlier_fraction = 0.05;
    options.include_normals = true;
    options.seed = 2;
    const VirtualScan scan = virtualScanOfBody(defaultModel(), truth, options);
    FitInput fit_input;
    fit_input.points = scan.cloud.points;
    fit_input.normals = scan.cloud.normals;
    const Points vertices = posedMesh(defaultModel(), truth).vertices;
    for (int vertex : {0, 5000}) fit_input.landmarks[vertex] = vertices.row(vertex).transpose();
    return fit_input;
  }();
  return input;
}

// A short schedule: a pose-and-shape stage, then a fingers stage.
FitOptions shortFit() {
  FitOptions options;
  FitStageOptions body;
  body.name = "body";
  body.fit_pose = true;
  body.fit_shape = true;
  body.iterations = 3;
  body.refresh_every = 3;
  FitStageOptions fingers;
  fingers.name = "fingers";
  fingers.fit_pose = true;
  fingers.fit_fingers = true;
  fingers.iterations = 1;
  fingers.refresh_every = 1;
  options.stages = {body, fingers};
  options.num_shape = 4;
  options.alignment_trial_points = 300;
  options.finger_min_scan_points = 0;  // the fingers stage fits both hands of the small scan
  return options;
}

// What a fit gives back, flattened for comparison.
struct Outcome {
  Eigen::VectorXd parameters;
  int isolated_points = 0;
  std::string details;

  bool operator==(const Outcome& other) const {
    return parameters.size() == other.parameters.size() && parameters == other.parameters &&
           isolated_points == other.isolated_points && details == other.details;
  }
};

Outcome fitWith(const FitOptions& options) {
  const FitResult fit = Fitter(defaultModel(), options).fit(smallScan());
  const BodyParameters& p = fit.parameters;
  Outcome outcome;
  outcome.parameters.resize(p.shape.size() + p.pose.size() + 4);
  outcome.parameters << p.shape, p.pose, p.translation, p.scale;
  outcome.isolated_points = fit.isolated_points;
  for (const FitStageReport& stage : fit.stages) outcome.details += stage.detail + ";";
  return outcome;
}

// A field, the mode it needs (applied to both fits) and the change.
struct FieldChange {
  std::string field;
  std::function<void(FitOptions&)> mode;
  std::function<void(FitOptions&)> change;
};

void noMode(FitOptions&) {}
void outliersOn(FitOptions& o) { o.outliers = true; }
void partialOn(FitOptions& o) { o.partial = true; }
void everyHandFitted(FitOptions& o) { o.finger_min_scan_points = 0; }

std::vector<FieldChange> fieldChanges() {
  std::vector<FieldChange> changes = {
      {"num_shape", noMode, [](FitOptions& o) { o.num_shape = 2; }},
      {"fit_scale", noMode, [](FitOptions& o) { o.fit_scale = true; }},
      {"distance_scale", noMode, [](FitOptions& o) { o.distance_scale = 0.05; }},
      {"model_to_scan_max_vertices", noMode, [](FitOptions& o) { o.model_to_scan_max_vertices = 300; }},
      {"normal_threshold_degrees", noMode, [](FitOptions& o) { o.normal_threshold_degrees = 20.0; }},
      {"shape_prior_weight", noMode, [](FitOptions& o) { o.shape_prior_weight = 1.0; }},
      {"pose_prior_weight", noMode, [](FitOptions& o) { o.pose_prior_weight = 1.0; }},
      {"joint_limits_weight", noMode, [](FitOptions& o) { o.joint_limits_weight = 100.0; }},
      {"stiff_joint_prior_weight", noMode, [](FitOptions& o) { o.stiff_joint_prior_weight = 1e-5; }},
      {"stiff_joint_prefixes", noMode, [](FitOptions& o) { o.stiff_joint_prefixes = {"thumb_"}; }},
      {"finger_min_scan_points", noMode, [](FitOptions& o) { o.finger_min_scan_points = 100000; }},
      {"finger_max_scan_points", everyHandFitted, [](FitOptions& o) { o.finger_max_scan_points = 20; }},
      {"partial", noMode, [](FitOptions& o) { o.partial = true; }},
      {"partial_support_distance", partialOn, [](FitOptions& o) { o.partial_support_distance = 0.03; }},
      {"outliers", noMode, [](FitOptions& o) { o.outliers = true; }},
      {"outliers_isolation_k", outliersOn, [](FitOptions& o) { o.outliers_isolation_k = 3; }},
      {"outliers_isolation_factor", outliersOn, [](FitOptions& o) { o.outliers_isolation_factor = 1.5; }},
      {"outliers_model_to_scan_factor", outliersOn, [](FitOptions& o) { o.outliers_model_to_scan_factor = 0.2; }},
      {"outliers_cutoff_factor", outliersOn, [](FitOptions& o) { o.outliers_cutoff_factor = 1.0; }},
      {"outliers_min_cutoff", outliersOn, [](FitOptions& o) { o.outliers_min_cutoff = 1.0; }},
      {"alignment_rotations", noMode, [](FitOptions& o) { o.alignment_rotations = 3; }},
      {"alignment_iterations", noMode, [](FitOptions& o) { o.alignment_iterations = 1; }},
      {"alignment_points", noMode, [](FitOptions& o) { o.alignment_points = 200; }},
      {"alignment_trial_points", noMode, [](FitOptions& o) { o.alignment_trial_points = 0; }},
      {"stages", noMode, [](FitOptions& o) { o.stages.pop_back(); }},
  };
  const std::vector<std::pair<std::string, DataTermOptions FitOptions::*>> terms = {
      {"scan_to_model", &FitOptions::scan_to_model},
      {"model_to_scan", &FitOptions::model_to_scan},
      {"landmarks", &FitOptions::landmarks}};
  for (const auto& [name, term_pointer] : terms) {
    const auto term = term_pointer;
    // loss_sigma scales a robust loss; least squares (the landmarks' default) has none.
    const auto robust = [term](FitOptions& o) { (o.*term).loss = LossType::Cauchy; };
    changes.push_back({name + ".weight", noMode, [term](FitOptions& o) { (o.*term).weight *= 4.0; }});
    changes.push_back({name + ".loss", noMode, [term](FitOptions& o) {
                         (o.*term).loss = (o.*term).loss == LossType::Welsch ? LossType::Huber : LossType::Welsch;
                       }});
    changes.push_back({name + ".loss_sigma", robust, [term](FitOptions& o) { (o.*term).loss_sigma *= 0.25; }});
    // A landmark is a point with no plane: its point_to_plane is refused (test below).
    if (name == "landmarks") continue;
    changes.push_back({name + ".point_to_plane", noMode,
                       [term](FitOptions& o) { (o.*term).point_to_plane = !(o.*term).point_to_plane; }});
  }
  return changes;
}

using FitOptionsEffect = testing::DefaultModelTest;

TEST_F(FitOptionsEffect, EveryConfigurableFieldChangesTheFit) {
  std::map<std::string, Outcome> baselines;  // per mode, of the fit without the change
  const auto baseline = [&](const FieldChange& change) {
    FitOptions options = shortFit();
    change.mode(options);
    const std::string mode = std::to_string(options.outliers) + std::to_string(options.partial) +
                             lossTypeName(options.scan_to_model.loss) + lossTypeName(options.model_to_scan.loss) +
                             lossTypeName(options.landmarks.loss);
    if (!baselines.count(mode)) baselines[mode] = fitWith(options);
    return baselines[mode];
  };
  for (const FieldChange& change : fieldChanges()) {
    FitOptions options = shortFit();
    change.mode(options);
    change.change(options);
    EXPECT_FALSE(fitWith(options) == baseline(change)) << change.field << " changed nothing in the fit";
  }
  // The comparison itself tells fits apart only by their options: the same options twice
  // give the same outcome.
  const std::string defaults =
      "00" + lossTypeName(LossType::Cauchy) + lossTypeName(LossType::Cauchy) + lossTypeName(LossType::LeastSquares);
  EXPECT_TRUE(fitWith(shortFit()) == baselines.at(defaults));
}

TEST_F(FitOptionsEffect, LandmarksArePointToPointOnly) {
  FitOptions options = shortFit();
  options.landmarks.point_to_plane = true;
  try {
    Fitter(defaultModel(), options);
    FAIL() << "landmarks.point_to_plane was accepted";
  } catch (const Error& error) {
    EXPECT_THAT(std::string(error.what()), ::testing::HasSubstr("landmarks.point_to_plane"));
  }
}

}  // namespace
}  // namespace humanfit
