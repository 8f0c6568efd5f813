// Forward pass: against an independent plain-loop implementation of SMPL eqs. 2-4, rest
// pose and rigid root rotation properties, and Jet derivatives against finite differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <random>

#include "humanfit/bodymodel/body_transform.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

// A small model with random data: a branching 5-joint skeleton, 4 shape components and
// pose blend shapes.
BodyModel smallRandomModel(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int num_vertices = 40, num_joints = 5, num_shape = 4;
  BodyModel model;
  model.parents = {-1, 0, 1, 0, 3};
  for (int k = 0; k < num_joints; ++k) model.joint_names.push_back("joint" + std::to_string(k));
  model.template_vertices = Points::NullaryExpr(num_vertices, 3, [&] { return uniform(random); });
  model.shape_directions =
      Eigen::MatrixXd::NullaryExpr(3 * num_vertices, num_shape, [&] { return 0.1 * uniform(random); });
  model.pose_directions = PoseDirections(Eigen::MatrixXf::NullaryExpr(
      3 * num_vertices, 9 * (num_joints - 1), [&] { return static_cast<float>(0.05 * uniform(random)); }));
  Eigen::MatrixXd weights = Eigen::MatrixXd::NullaryExpr(
      num_vertices, num_joints, [&] { return uniform(random) > 0.2 ? 0.0 : 1.0 + uniform(random); });
  for (int i = 0; i < num_vertices; ++i) {
    weights(i, i % num_joints) += 1.0;
    weights.row(i) /= weights.row(i).sum();
  }
  model.skinning_weights = weights.sparseView();
  Eigen::MatrixXd regressor = Eigen::MatrixXd::Zero(num_joints, num_vertices);
  for (int k = 0; k < num_joints; ++k) {
    for (int j = 0; j < 6; ++j) regressor(k, (7 * k + 3 * j) % num_vertices) += 1.0 + 0.5 * uniform(random);
    regressor.row(k) /= regressor.row(k).sum();
  }
  model.joint_regressor = regressor.sparseView();
  model.faces.resize(num_vertices - 2, 3);
  for (int f = 0; f < num_vertices - 2; ++f) model.faces.row(f) << f, f + 1, f + 2;
  return model;
}

// Independent reference: dense matrices, 4x4 homogeneous transforms, Eigen::AngleAxisd.
Eigen::MatrixXd referenceVertices(const BodyModel& model, const Eigen::VectorXd& shape, const Eigen::VectorXd& pose,
                                  const Eigen::Vector3d& translation, double scale, bool pose_blend_shapes) {
  const int nv = model.numVertices(), nj = model.numJoints();
  const Eigen::MatrixXd regressor = Eigen::MatrixXd(model.joint_regressor);
  const Eigen::MatrixXd weights = Eigen::MatrixXd(model.skinning_weights);
  std::vector<double> shaped(3 * nv);
  for (int i = 0; i < nv; ++i) {
    for (int c = 0; c < 3; ++c) {
      double value = model.template_vertices(i, c);
      for (int k = 0; k < shape.size(); ++k) value += model.shape_directions(3 * i + c, k) * shape[k];
      shaped[3 * i + c] = value;
    }
  }
  std::vector<Eigen::Vector3d> joints(nj, Eigen::Vector3d::Zero());
  for (int k = 0; k < nj; ++k) {
    for (int i = 0; i < nv; ++i) {
      for (int c = 0; c < 3; ++c) joints[k][c] += regressor(k, i) * shaped[3 * i + c];
    }
  }
  std::vector<Eigen::Matrix3d> rotations(nj);
  for (int k = 0; k < nj; ++k) {
    const Eigen::Vector3d w = pose.segment<3>(3 * k);
    rotations[k] =
        w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
  }
  std::vector<double> posed_rest = shaped;
  if (pose_blend_shapes && model.hasPoseBlendShapes()) {
    for (int k = 1; k < nj; ++k) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          const double feature = rotations[k](r, c) - (r == c ? 1.0 : 0.0);
          for (int i = 0; i < 3 * nv; ++i) posed_rest[i] += model.pose_directions(i, 9 * (k - 1) + 3 * r + c) * feature;
        }
      }
    }
  }
  std::vector<Eigen::Matrix4d> world(nj), skinning(nj);
  for (int k = 0; k < nj; ++k) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = rotations[k];
    const int p = model.parents[k];
    local.topRightCorner<3, 1>() = p < 0 ? joints[k] : Eigen::Vector3d(joints[k] - joints[p]);
    world[k] = p < 0 ? local : Eigen::Matrix4d(world[p] * local);
    Eigen::Matrix4d undo_rest = Eigen::Matrix4d::Identity();
    undo_rest.topRightCorner<3, 1>() = -joints[k];
    skinning[k] = world[k] * undo_rest;
  }
  Eigen::MatrixXd result(nv, 3);
  for (int i = 0; i < nv; ++i) {
    Eigen::Matrix4d blended = Eigen::Matrix4d::Zero();
    for (int k = 0; k < nj; ++k) blended += weights(i, k) * skinning[k];
    const Eigen::Vector4d rest(posed_rest[3 * i], posed_rest[3 * i + 1], posed_rest[3 * i + 2], 1.0);
    result.row(i) = (scale * (blended * rest).head<3>() + translation).transpose();
  }
  return result;
}

BodyParameters randomParameters(const BodyModel& model, std::mt19937& random, double pose_scale) {
  std::normal_distribution<double> normal(0.0, 1.0);
  BodyParameters parameters = BodyParameters::restPose(model);
  for (Eigen::Index k = 0; k < parameters.shape.size(); ++k) parameters.shape[k] = normal(random);
  for (Eigen::Index k = 0; k < parameters.pose.size(); ++k) parameters.pose[k] = pose_scale * normal(random);
  parameters.translation = Eigen::Vector3d(normal(random), normal(random), normal(random));
  parameters.scale = 0.8 + 0.4 * std::abs(normal(random));
  return parameters;
}

void expectMatchesReference(const BodyModel& model, unsigned seed, double pose_scale) {
  std::mt19937 random(seed);
  for (int trial = 0; trial < 3; ++trial) {
    const BodyParameters parameters = randomParameters(model, random, pose_scale);
    for (bool blend : {true, false}) {
      ForwardOptions options;
      options.use_pose_blend_shapes = blend;
      const Points vertices = evaluateBody(model, parameters, options).vertices;
      const Eigen::MatrixXd expected =
          referenceVertices(model, parameters.shape, parameters.pose, parameters.translation, parameters.scale, blend);
      EXPECT_LT((vertices - expected).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial << " blend " << blend;
    }
  }
}

TEST(Forward, SmallModelMatchesIndependentImplementation) { expectMatchesReference(smallRandomModel(3), 11, 0.5); }

TEST(Forward, RestPoseZeroShapeIsTheTemplateExactly) {
  const BodyModel model = smallRandomModel(4);
  const Points vertices = evaluateBody(model, BodyParameters::restPose(model)).vertices;
  EXPECT_TRUE((vertices.array() == model.template_vertices.array()).all());
}

TEST(Forward, RootRotationIsRigidAboutTheRoot) {
  const BodyModel model = smallRandomModel(5);
  std::mt19937 random(7);
  BodyParameters parameters = randomParameters(model, random, 0.4);
  parameters.translation.setZero();
  parameters.scale = 1.0;
  parameters.pose.head<3>().setZero();
  const BodyState<double> unrotated = evaluateBody(model, parameters);
  const Eigen::Vector3d axis_angle(0.3, -1.1, 0.7);
  parameters.pose.head<3>() = axis_angle;
  const BodyState<double> rotated = evaluateBody(model, parameters);
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  const Eigen::RowVector3d root = unrotated.rest_joints.row(0);
  for (int i = 0; i < model.numVertices(); ++i) {
    const Eigen::RowVector3d expected = (rotation * (unrotated.vertices.row(i) - root).transpose()).transpose() + root;
    EXPECT_LT((rotated.vertices.row(i) - expected).norm(), 1e-12) << "vertex " << i;
  }
}

TEST(Forward, PosedJointsFollowTheirTransforms) {
  const BodyModel model = smallRandomModel(6);
  std::mt19937 random(8);
  const BodyParameters parameters = randomParameters(model, random, 0.6);
  const BodyState<double> state = evaluateBody(model, parameters);
  // A vertex weighted fully to one joint and lying at that joint's rest position lands on
  // the posed joint: check via the transform itself, G_k applied to the origin of the joint.
  for (int k = 0; k < model.numJoints(); ++k) {
    const Eigen::Vector3d from_skinning =
        state.skinning_transforms[k].leftCols<3>() * state.rest_joints.row(k).transpose() +
        state.skinning_transforms[k].col(3);
    const Eigen::Vector3d posed = parameters.scale * from_skinning + parameters.translation;
    EXPECT_LT((posed - state.posed_joints.row(k).transpose()).norm(), 1e-12);
  }
}

TEST(Forward, RejectsWrongParameterSizes) {
  const BodyModel model = smallRandomModel(9);
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.pose.resize(7);
  EXPECT_THROW(evaluateBody(model, parameters), Error);
  parameters = BodyParameters::restPose(model);
  parameters.shape.resize(model.numShapeComponents() + 1);
  parameters.shape.setZero();
  EXPECT_THROW(evaluateBody(model, parameters), Error);
  parameters = BodyParameters::restPose(model);
  parameters.pose[4] = std::nan("");
  EXPECT_THROW(evaluateBody(model, parameters), Error);
}

// Jet derivatives of every posed vertex coordinate with respect to each parameter (pose,
// shape, translation, scale), against central finite differences.
void expectJetDerivativesMatchFiniteDifferences(const BodyModel& model, const BodyParameters& at, double tolerance) {
  constexpr int kChunk = 4;
  using Jet = ceres::Jet<double, kChunk>;
  // Flat parameter vector: shape, pose, translation, scale.
  const int ns = static_cast<int>(at.shape.size()), np = static_cast<int>(at.pose.size());
  const int total = ns + np + 4;
  Eigen::VectorXd flat(total);
  flat << at.shape, at.pose, at.translation, at.scale;
  auto evaluateFlat = [&](const Eigen::VectorXd& x) {
    BodyParameters p = at;
    p.shape = x.head(ns);
    p.pose = x.segment(ns, np);
    p.translation = x.segment<3>(ns + np);
    p.scale = x[ns + np + 3];
    return Points(evaluateBody(model, p).vertices);
  };
  double worst = 0;
  for (int start = 0; start < total; start += kChunk) {
    std::vector<Jet> x(total);
    for (int i = 0; i < total; ++i) {
      x[i] = Jet(flat[i]);
      if (i >= start && i < start + kChunk) x[i].v[i - start] = 1.0;
    }
    BodyState<Jet> state;
    evaluateBody<Jet>(model, x.data(), ns, x.data() + ns, x.data() + ns + np, x[ns + np + 3], state);
    for (int d = 0; d < kChunk && start + d < total; ++d) {
      const double h = 1e-6;
      Eigen::VectorXd plus = flat, minus = flat;
      plus[start + d] += h;
      minus[start + d] -= h;
      const Points numeric = (evaluateFlat(plus) - evaluateFlat(minus)) / (2 * h);
      Points analytic(numeric.rows(), 3);
      for (Eigen::Index i = 0; i < numeric.rows(); ++i) {
        for (int c = 0; c < 3; ++c) analytic(i, c) = state.vertices(i, c).v[d];
      }
      const double error = (analytic - numeric).norm() / std::max(1.0, numeric.norm());
      worst = std::max(worst, error);
      EXPECT_LT(error, tolerance) << "parameter " << start + d;
    }
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(ForwardDerivatives, JetsMatchFiniteDifferencesOnSmallModel) {
  const BodyModel model = smallRandomModel(10);
  std::mt19937 random(12);
  expectJetDerivativesMatchFiniteDifferences(model, randomParameters(model, random, 0.5), 1e-6);
}

TEST(ForwardDerivatives, JetsMatchFiniteDifferencesAtZeroPose) {
  const BodyModel model = smallRandomModel(13);
  BodyParameters at = BodyParameters::restPose(model);
  at.shape.setConstant(0.3);
  expectJetDerivativesMatchFiniteDifferences(model, at, 1e-6);
}

// The default model built from the MakeHuman assets.
class DefaultModelForward : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (testing::haveDefaultModel()) model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static BodyModel* model_;
};
BodyModel* DefaultModelForward::model_ = nullptr;

TEST_F(DefaultModelForward, MatchesIndependentImplementation) { expectMatchesReference(*model_, 21, 0.3); }

TEST_F(DefaultModelForward, RestPoseZeroShapeIsTheTemplateExactly) {
  const Points vertices = evaluateBody(*model_, BodyParameters::restPose(*model_)).vertices;
  EXPECT_TRUE((vertices.array() == model_->template_vertices.array()).all());
}

TEST_F(DefaultModelForward, JetsMatchFiniteDifferences) {
  // A reduced model (every 20th vertex) keeps the test fast; the derivative code is the same.
  BodyModel reduced = *model_;
  std::vector<int> kept;
  for (int i = 0; i < model_->numVertices(); i += 20) kept.push_back(i);
  reduced.template_vertices.resize(kept.size(), 3);
  reduced.shape_directions.resize(3 * kept.size(), model_->numShapeComponents());
  std::vector<Eigen::Triplet<double>> weights;
  for (std::size_t r = 0; r < kept.size(); ++r) {
    reduced.template_vertices.row(r) = model_->template_vertices.row(kept[r]);
    reduced.shape_directions.middleRows(3 * r, 3) = model_->shape_directions.middleRows(3 * kept[r], 3);
    for (SparseMatrixRowMajor::InnerIterator it(model_->skinning_weights, kept[r]); it; ++it) {
      weights.emplace_back(static_cast<int>(r), static_cast<int>(it.col()), it.value());
    }
  }
  reduced.skinning_weights.resize(static_cast<Eigen::Index>(kept.size()), model_->numJoints());
  reduced.skinning_weights.setFromTriplets(weights.begin(), weights.end());
  // Joints regressed from the full model's rest joints cannot be expressed on the subset,
  // so regress each joint from its nearest kept vertex; the chain structure is unchanged.
  std::vector<Eigen::Triplet<double>> regressor;
  const Points rest_joints = model_->joint_regressor * model_->template_vertices;
  for (int k = 0; k < model_->numJoints(); ++k) {
    Eigen::Index nearest = 0;
    (reduced.template_vertices.rowwise() - rest_joints.row(k)).rowwise().squaredNorm().minCoeff(&nearest);
    regressor.emplace_back(k, static_cast<int>(nearest), 1.0);
  }
  reduced.joint_regressor.resize(model_->numJoints(), static_cast<Eigen::Index>(kept.size()));
  reduced.joint_regressor.setFromTriplets(regressor.begin(), regressor.end());
  reduced.faces.resize(0, 3);
  std::mt19937 random(22);
  expectJetDerivativesMatchFiniteDifferences(reduced, randomParameters(reduced, random, 0.3), 1e-6);
}

}  // namespace
}  // namespace humanfit

namespace humanfit {
namespace {

using BodyTransformTest = testing::DefaultModelTest;

TEST_F(BodyTransformTest, TransformedParametersPoseTheTransformedBody) {
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.shape = Eigen::VectorXd::LinSpaced(4, -1.0, 1.0);
  parameters.pose.head<3>() = Eigen::Vector3d(0.2, -0.4, 0.1);
  parameters.pose.segment<3>(3 * 5) = Eigen::Vector3d(0.3, 0.1, -0.2);
  parameters.translation = Eigen::Vector3d(0.5, -0.2, 1.0);
  parameters.scale = 1.1;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const double scale = 0.8;
  const Eigen::Vector3d translation(-1.0, 2.0, 0.3);
  const Points before = posedMesh(model, parameters).vertices;
  const Points after =
      posedMesh(model, transformBodyParameters(model, parameters, rotation, scale, translation)).vertices;
  const Points expected = ((scale * before * rotation.transpose()).rowwise() + translation.transpose()).eval();
  EXPECT_LT((after - expected).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace humanfit
