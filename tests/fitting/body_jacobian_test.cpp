// The fitter's analytic Jacobians (BodyEvaluationCallback, CorrespondenceGroupCost) against
// ceres::Jet through evaluateBody<T> and against central finite differences, on the
// default model at a random pose, shape, translation and scale (seeded).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <random>
#include <string>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/internal/body_evaluation_callback.h"
#include "humanfit/fitting/internal/correspondence_costs.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

constexpr int kNumShape = 10;
constexpr int kJetSize = 16;
using Jet = ceres::Jet<double, kJetSize>;

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

BodyParameterBlocks randomBlocks(const BodyModel& model, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  BodyParameterBlocks blocks;
  blocks.pose = Eigen::VectorXd::NullaryExpr(3 * model.numJoints(), [&] { return 0.3 * normal(random); });
  blocks.shape = Eigen::VectorXd::NullaryExpr(kNumShape, [&] { return normal(random); });
  blocks.translation = Eigen::Vector3d(0.1, -0.2, 0.3);
  blocks.scale = 1.1;
  return blocks;
}

// All parameters as one vector: pose (3#J), shape, translation, scale.
Eigen::VectorXd flatten(const BodyParameterBlocks& blocks) {
  Eigen::VectorXd x(blocks.pose.size() + blocks.shape.size() + 4);
  x << blocks.pose, blocks.shape, blocks.translation, blocks.scale;
  return x;
}

template <typename T>
PointsOf<T> verticesAt(const BodyModel& model, const std::vector<T>& x) {
  const int num_pose = 3 * model.numJoints();
  BodyState<T> state;
  ForwardOptions options;
  options.use_pose_blend_shapes = false;
  evaluateBody<T>(model, x.data() + num_pose, kNumShape, x.data(), x.data() + num_pose + kNumShape,
                  x[num_pose + kNumShape + 3], state, options);
  return state.vertices;
}

// The analytic Jacobian of vertex i as a dense 3 by (3#J + K + 4) matrix.
Eigen::MatrixXd analyticJacobian(const BodyEvaluationCallback& body, int i) {
  const BodyModel& model = body.model();
  const int num_pose = 3 * model.numJoints();
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(3, num_pose + kNumShape + 4);
  for (int s = 0; s < body.numInfluencingJoints(i); ++s) {
    jacobian.middleCols(3 * body.influencingJoints(i)[s], 3) =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(body.poseJacobian(i, s));
  }
  jacobian.middleCols(num_pose, kNumShape) =
      Eigen::Map<const Eigen::Matrix<double, 3, kNumShape, Eigen::RowMajor>>(body.shapeJacobian(i));
  jacobian.middleCols(num_pose + kNumShape, 3).setIdentity();
  jacobian.col(num_pose + kNumShape + 3) = Eigen::Map<const Eigen::Vector3d>(body.scaleJacobian(i));
  return jacobian;
}

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference) {
  return (a - reference).lpNorm<Eigen::Infinity>() / std::max(1.0, reference.lpNorm<Eigen::Infinity>());
}

using BodyJacobianTest = testing::DefaultModelTest;

TEST_F(BodyJacobianTest, AnalyticMatchesJetsAndFiniteDifferences) {
  const BodyModel& model = defaultModel();
  BodyParameterBlocks blocks = randomBlocks(model, 11);
  BodyEvaluationCallback body(model, blocks);
  std::mt19937 random(12);
  std::uniform_int_distribution<int> pick(0, model.numVertices() - 1);
  std::vector<int> vertices;
  for (int n = 0; n < 40; ++n) vertices.push_back(pick(random));
  body.setJacobianVertices(vertices);
  body.evaluate(true);

  const Eigen::VectorXd x = flatten(blocks);
  const int num_parameters = static_cast<int>(x.size());
  // Values agree with the plain forward pass.
  const PointsOf<double> plain = verticesAt<double>(model, std::vector<double>(x.data(), x.data() + x.size()));
  EXPECT_LT((plain - body.vertices()).lpNorm<Eigen::Infinity>(), 1e-12);

  // Jets, kJetSize parameters at a time.
  std::vector<Eigen::MatrixXd> jet_jacobians(vertices.size(), Eigen::MatrixXd::Zero(3, num_parameters));
  for (int first = 0; first < num_parameters; first += kJetSize) {
    std::vector<Jet> jets(num_parameters);
    for (int p = 0; p < num_parameters; ++p) jets[p] = Jet(x[p]);
    for (int p = first; p < std::min(num_parameters, first + kJetSize); ++p) jets[p].v[p - first] = 1.0;
    const PointsOf<Jet> posed = verticesAt<Jet>(model, jets);
    for (size_t n = 0; n < vertices.size(); ++n) {
      for (int c = 0; c < 3; ++c) {
        for (int p = first; p < std::min(num_parameters, first + kJetSize); ++p) {
          jet_jacobians[n](c, p) = posed(vertices[n], c).v[p - first];
        }
      }
    }
  }
  // Central finite differences.
  std::vector<Eigen::MatrixXd> numeric_jacobians(vertices.size(), Eigen::MatrixXd::Zero(3, num_parameters));
  const double step = 1e-6;
  for (int p = 0; p < num_parameters; ++p) {
    std::vector<double> plus(x.data(), x.data() + num_parameters), minus = plus;
    plus[p] += step;
    minus[p] -= step;
    const PointsOf<double> forward = verticesAt<double>(model, plus), backward = verticesAt<double>(model, minus);
    for (size_t n = 0; n < vertices.size(); ++n) {
      numeric_jacobians[n].col(p) = (forward.row(vertices[n]) - backward.row(vertices[n])).transpose() / (2 * step);
    }
  }
  double worst_jet = 0.0, worst_numeric = 0.0;
  for (size_t n = 0; n < vertices.size(); ++n) {
    const Eigen::MatrixXd analytic = analyticJacobian(body, vertices[n]);
    worst_jet = std::max(worst_jet, relativeError(analytic, jet_jacobians[n]));
    worst_numeric = std::max(worst_numeric, relativeError(analytic, numeric_jacobians[n]));
  }
  EXPECT_LT(worst_jet, 1e-9);
  EXPECT_LT(worst_numeric, 1e-6);
}

// A group cost's residuals and Jacobian blocks at the blocks' values (the body evaluated
// there with Jacobians).
struct GroupEvaluation {
  std::vector<double> residuals;
  std::vector<Eigen::MatrixXd> jacobians;  // per parameter block: residuals by block size
};
GroupEvaluation evaluateGroup(const CorrespondenceGroupCost& cost, std::vector<double*>& pointers,
                              BodyEvaluationCallback& body) {
  body.evaluate(true);
  const int num_residuals = cost.num_residuals();
  GroupEvaluation result;
  result.residuals.resize(num_residuals);
  std::vector<std::vector<double>> storage(pointers.size());
  std::vector<double*> jacobian_pointers;
  for (size_t b = 0; b < pointers.size(); ++b) {
    storage[b].resize(num_residuals * cost.parameter_block_sizes()[b]);
    jacobian_pointers.push_back(storage[b].data());
  }
  EXPECT_TRUE(cost.Evaluate(pointers.data(), result.residuals.data(), jacobian_pointers.data()));
  for (size_t b = 0; b < pointers.size(); ++b) {
    const int size = cost.parameter_block_sizes()[b];
    result.jacobians.push_back(Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        storage[b].data(), num_residuals, size));
  }
  return result;
}

// Central differences of the residuals with respect to block b's values (the callback
// re-evaluated at each step): residuals by block size.
Eigen::MatrixXd numericJacobian(const CorrespondenceGroupCost& cost, std::vector<double*>& pointers,
                                BodyEvaluationCallback& body, int b) {
  const int size = cost.parameter_block_sizes()[b];
  const int num_residuals = cost.num_residuals();
  Eigen::MatrixXd jacobian(num_residuals, size);
  for (int p = 0; p < size; ++p) {
    const double saved = pointers[b][p];
    const double step = 1e-6;
    Eigen::VectorXd forward(num_residuals), backward(num_residuals);
    pointers[b][p] = saved + step;
    body.evaluate(false);
    cost.Evaluate(pointers.data(), forward.data(), nullptr);
    pointers[b][p] = saved - step;
    body.evaluate(false);
    cost.Evaluate(pointers.data(), backward.data(), nullptr);
    pointers[b][p] = saved;
    jacobian.col(p) = (forward - backward) / (2 * step);
  }
  body.evaluate(false);
  return jacobian;
}

// Three pairs in one group, point-to-plane and point-to-point: a triangle point far from its
// target (the Cauchy loss's flat part), a vertex on its target (s = 0) and a vertex a little
// off. Under least squares with unit weights the rows are the plain residuals and their
// Jacobian blocks match central differences. Under the Cauchy loss with pair weights a, as
// Ceres' loss handling would give: the cost is sum a rho(s) / 2, the rows are
// sqrt(a rho'(s)) times the plain ones, the last row has a zero Jacobian, and the gradient
// J^T r matches central differences of the cost.
TEST_F(BodyJacobianTest, CorrespondenceGroupCostMatchesFiniteDifferences) {
  const BodyModel& model = defaultModel();
  BodyParameterBlocks blocks = randomBlocks(model, 21);
  BodyEvaluationCallback body(model, blocks);
  body.evaluate(false);
  const int face = 1234;
  ModelPoint triangle;
  triangle.num_corners = 3;
  for (int c = 0; c < 3; ++c) triangle.vertices[c] = model.faces(face, c);
  triangle.weights[0] = 0.2;
  triangle.weights[1] = 0.5;
  triangle.weights[2] = 0.3;
  ModelPoint on_target, near_target;
  on_target.vertices[0] = model.faces(face, 1);
  near_target.vertices[0] = model.faces(face + 1, 2);
  const std::vector<ModelPoint> points = {triangle, on_target, near_target};
  const std::vector<Eigen::Vector3d> targets = {
      Eigen::Vector3d(0.05, 0.9, 0.1), body.vertices().row(on_target.vertices[0]).transpose(),
      body.vertices().row(near_target.vertices[0]).transpose() + Eigen::Vector3d(0.004, -0.002, 0.003)};
  const std::vector<double> weights = {0.7, 1.3, 0.4};
  std::vector<int> joints, used;
  for (const ModelPoint& point : points) {
    const std::vector<int> moving = jointsMoving(body, point);
    std::vector<int> merged;
    std::set_union(joints.begin(), joints.end(), moving.begin(), moving.end(), std::back_inserter(merged));
    joints = merged;
    for (int c = 0; c < point.num_corners; ++c) used.push_back(point.vertices[c]);
  }
  body.setJacobianVertices(used);
  const double distance_scale = 0.01;
  const RobustLoss least_squares(LossType::LeastSquares, 1.0);
  const RobustLoss cauchy = makeRobustLoss(LossType::Cauchy, 0.02 / distance_scale);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.4, 0.8).normalized();
  for (const bool point_to_plane : {true, false}) {
    const std::string mode = point_to_plane ? "point-to-plane" : "point-to-point";
    const int rows = point_to_plane ? 1 : 3;
    CorrespondenceGroupCost plain(body, joints, least_squares, point_to_plane, distance_scale);
    CorrespondenceGroupCost robust(body, joints, cauchy, point_to_plane, distance_scale);
    for (size_t n = 0; n < points.size(); ++n) {
      plain.addPair(points[n], targets[n], normal, 1.0);
      robust.addPair(points[n], targets[n], normal, weights[n]);
    }
    ASSERT_EQ(robust.num_residuals(), 3 * rows + 1);
    std::vector<double*> pointers = robust.parameterBlocks(blocks);
    ASSERT_EQ(pointers.size(), robust.parameter_block_sizes().size());
    const GroupEvaluation raw = evaluateGroup(plain, pointers, body);
    const GroupEvaluation weighted = evaluateGroup(robust, pointers, body);

    double worst = 0.0, worst_gradient = 0.0;
    double cost = 0.0;
    std::vector<double> root_weights;
    for (size_t n = 0; n < points.size(); ++n) {
      double s = 0.0;
      for (int r = 0; r < rows; ++r) s += std::pow(raw.residuals[rows * n + r], 2);
      double rho[3];
      cauchy.evaluateSquared(s, rho);
      cost += 0.5 * weights[n] * rho[0];
      root_weights.push_back(std::sqrt(weights[n] * rho[1]));
      if (n == 0) {
        EXPECT_LT(rho[1], 0.5) << "the far pair is down-weighted";
      }
    }
    EXPECT_NEAR(
        0.5 * Eigen::Map<const Eigen::VectorXd>(weighted.residuals.data(), robust.num_residuals()).squaredNorm(), cost,
        1e-12 * cost)
        << mode;
    for (size_t b = 0; b < pointers.size(); ++b) {
      const Eigen::MatrixXd numeric = numericJacobian(plain, pointers, body, static_cast<int>(b));
      worst = std::max(
          worst, (raw.jacobians[b] - numeric).cwiseAbs().maxCoeff() / std::max(1.0, numeric.cwiseAbs().maxCoeff()));
      for (size_t n = 0; n < points.size(); ++n) {
        const Eigen::MatrixXd expected = root_weights[n] * raw.jacobians[b].middleRows(rows * n, rows);
        EXPECT_LT((weighted.jacobians[b].middleRows(rows * n, rows) - expected).cwiseAbs().maxCoeff(), 1e-12)
            << mode << ", block " << b << ", pair " << n;
      }
      EXPECT_EQ(weighted.jacobians[b].bottomRows(1).cwiseAbs().maxCoeff(), 0.0) << mode;
      // The robust cost's gradient: J^T r against central differences of 0.5 |r|^2, which
      // are r^T times the central differences of r.
      const Eigen::VectorXd residuals =
          Eigen::Map<const Eigen::VectorXd>(weighted.residuals.data(), robust.num_residuals());
      const Eigen::VectorXd gradient = weighted.jacobians[b].transpose() * residuals;
      const Eigen::VectorXd numeric_gradient =
          numericJacobian(robust, pointers, body, static_cast<int>(b)).transpose() * residuals;
      worst_gradient = std::max(worst_gradient, (gradient - numeric_gradient).cwiseAbs().maxCoeff() /
                                                    std::max(1.0, numeric_gradient.cwiseAbs().maxCoeff()));
    }
    EXPECT_LT(worst, 1e-6) << mode;
    EXPECT_LT(worst_gradient, 1e-6) << mode;
  }
}

}  // namespace
}  // namespace humanfit
