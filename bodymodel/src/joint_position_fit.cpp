#include "joint_position_fit.h"

#include <ceres/ceres.h>

#include "humanfit/bodymodel/rotation.h"

namespace humanfit {
namespace detail {
namespace {

// Posed joints from rest joints and a pose: G_0 = [R(p_0) | J_0],
// G_k = G_parent [R(p_k) | J_k - J_parent] (forward.h), positions + translation.
template <typename T>
void posedJointPositions(const std::vector<int>& parents, const std::vector<Eigen::Matrix<T, 3, 1>>& rest,
                         const T* pose, const T* translation, std::vector<Eigen::Matrix<T, 3, 1>>& posed) {
  const std::size_t count = parents.size();
  std::vector<Eigen::Matrix<T, 3, 3>> rotations(count);
  posed.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Matrix<T, 3, 3> local = axisAngleToRotation(pose + 3 * k);
    const int parent = parents[k];
    if (parent < 0) {
      rotations[k] = local;
      posed[k] = rest[k];
    } else {
      rotations[k] = rotations[parent] * local;
      posed[k] = posed[parent] + rotations[parent] * (rest[k] - rest[parent]);
    }
  }
  const Eigen::Matrix<T, 3, 1> shift(translation[0], translation[1], translation[2]);
  for (auto& joint : posed) joint += shift;
}

struct JointTargetsResidual {
  const std::vector<int>& parents;
  const Points& base_joints;
  const std::vector<Points>& shape_derivatives;
  const std::vector<int>& joints;
  const Points& targets;
  int num_shape;  // betas in the third parameter block (none when 0)

  // parameters: pose, translation[, shape]
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const std::size_t count = parents.size();
    std::vector<Eigen::Matrix<T, 3, 1>> rest(count);
    for (std::size_t k = 0; k < count; ++k) {
      rest[k] = base_joints.row(k).transpose().cast<T>();
      for (int b = 0; b < num_shape; ++b)
        rest[k] += parameters[2][b] * shape_derivatives[b].row(k).transpose().cast<T>();
    }
    std::vector<Eigen::Matrix<T, 3, 1>> posed;
    posedJointPositions(parents, rest, parameters[0], parameters[1], posed);
    for (std::size_t i = 0; i < joints.size(); ++i) {
      for (int c = 0; c < 3; ++c) residuals[3 * i + c] = posed[joints[i]][c] - T(targets(i, c));
    }
    return true;
  }
};

// w_k (p_k - p_start,k) over the non-root joints, or w * limit residuals.
struct PoseTermResidual {
  const Eigen::VectorXd& start;
  const JointLimits* limits;  // null: the start term
  double weight;
  const Eigen::VectorXd* joint_weights;  // the start term: one weight per pose value

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* pose = parameters[0];
    const int n = static_cast<int>(start.size());
    if (limits) {
      limits->residuals(pose, residuals);
      for (int i = 0; i < n; ++i) residuals[i] *= T(weight);
      return true;
    }
    for (int i = 0; i < n; ++i) residuals[i] = i < 3 ? T(0) : T((*joint_weights)[i]) * (pose[i] - T(start[i]));
    return true;
  }
};

struct ShapeResidual {
  int count;
  double weight;
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* shape = parameters[0];
    for (int b = 0; b < count; ++b) residuals[b] = T(weight) * shape[b];
    return true;
  }
};

constexpr int kStride = 8;

}  // namespace

JointPositionFit::JointPositionFit(const BodyModel& model, int num_shape) : model_(model) {
  base_joints_ = model.joint_regressor * model.template_vertices;
  shape_derivatives_.resize(num_shape);
  for (int b = 0; b < num_shape; ++b) {
    const Eigen::Map<const Points> direction(model.shape_directions.col(b).data(), model.numVertices(), 3);
    shape_derivatives_[b] = model.joint_regressor * direction;
  }
}

Points JointPositionFit::restJoints(const Eigen::VectorXd& shape) const {
  Points joints = base_joints_;
  for (Eigen::Index b = 0; b < shape.size(); ++b) joints += shape[b] * shape_derivatives_.at(b);
  return joints;
}

Points JointPositionFit::posedJoints(const Eigen::VectorXd& pose, const Eigen::VectorXd& shape,
                                     const Eigen::Vector3d& translation) const {
  const Points rest = restJoints(shape);
  std::vector<Eigen::Vector3d> rest_joints(rest.rows()), posed;
  for (Eigen::Index k = 0; k < rest.rows(); ++k) rest_joints[k] = rest.row(k).transpose();
  posedJointPositions(model_.parents, rest_joints, pose.data(), translation.data(), posed);
  Points out(posed.size(), 3);
  for (std::size_t k = 0; k < posed.size(); ++k) out.row(k) = posed[k].transpose();
  return out;
}

void JointPositionFit::fit(const std::vector<int>& joints, const Points& targets, const JointLimits* limits,
                           bool fit_shape, const JointPositionFitOptions& options, Eigen::VectorXd& pose,
                           Eigen::Vector3d& translation, Eigen::VectorXd& shape) const {
  const int num_pose = static_cast<int>(pose.size());
  const int num_shape = static_cast<int>(shape.size());
  ceres::Problem problem;
  // The residual functors hold references: everything they read lives until Solve returns.
  const Eigen::VectorXd start = pose;
  Eigen::VectorXd start_weights = Eigen::VectorXd::Constant(num_pose, options.pose_weight);
  for (int k : options.held_joints) start_weights.segment<3>(3 * k).setConstant(options.held_joint_weight);
  auto* targets_cost = new ceres::DynamicAutoDiffCostFunction<JointTargetsResidual, kStride>(
      new JointTargetsResidual{model_.parents, base_joints_, shape_derivatives_, joints, targets, num_shape});
  targets_cost->AddParameterBlock(num_pose);
  targets_cost->AddParameterBlock(3);
  std::vector<double*> blocks = {pose.data(), translation.data()};
  if (num_shape > 0) {
    targets_cost->AddParameterBlock(num_shape);
    blocks.push_back(shape.data());
  }
  targets_cost->SetNumResiduals(3 * static_cast<int>(joints.size()));
  problem.AddResidualBlock(targets_cost, nullptr, blocks);
  if (num_shape > 0 && !fit_shape) problem.SetParameterBlockConstant(shape.data());

  auto* start_cost = new ceres::DynamicAutoDiffCostFunction<PoseTermResidual, kStride>(
      new PoseTermResidual{start, nullptr, 0.0, &start_weights});
  start_cost->AddParameterBlock(num_pose);
  start_cost->SetNumResiduals(num_pose);
  problem.AddResidualBlock(start_cost, nullptr, pose.data());
  if (limits) {
    auto* limit_cost = new ceres::DynamicAutoDiffCostFunction<PoseTermResidual, kStride>(
        new PoseTermResidual{start, limits, options.limit_weight, nullptr});
    limit_cost->AddParameterBlock(num_pose);
    limit_cost->SetNumResiduals(num_pose);
    problem.AddResidualBlock(limit_cost, nullptr, pose.data());
  }
  if (num_shape > 0 && fit_shape) {
    auto* shape_cost = new ceres::DynamicAutoDiffCostFunction<ShapeResidual, kStride>(
        new ShapeResidual{num_shape, options.shape_weight});
    shape_cost->AddParameterBlock(num_shape);
    shape_cost->SetNumResiduals(num_shape);
    problem.AddResidualBlock(shape_cost, nullptr, shape.data());
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
}

}  // namespace detail
}  // namespace humanfit
