#include "humanfit/bodymodel/forward.h"

#include <string>

namespace humanfit {

namespace forward_detail {

// The pose blend shapes dominate the forward pass: 3#V x 9(#J-1) products (4.3 million for
// SMPL), memory-bound. Each row is a dot product summed in 8 independent partial sums, which
// the compiler turns into SIMD without reordering anything (no -ffast-math needed); the
// x86-64-v3 clone (AVX2 + FMA) is picked at load time on CPUs that have it, so the binary
// stays portable. The result is deterministic for a given CPU.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define HUMANFIT_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define HUMANFIT_VECTOR_CLONES
#endif

HUMANFIT_VECTOR_CLONES
static void dotRowsAdd(const float* matrix, Eigen::Index rows, Eigen::Index columns, const double* x,
                       double* out) {
  constexpr int kLanes = 8;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const float* row = matrix + r * columns;
    double partial[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
    Eigen::Index c = 0;
    for (; c + kLanes <= columns; c += kLanes) {
      for (int lane = 0; lane < kLanes; ++lane) partial[lane] += static_cast<double>(row[c + lane]) * x[c + lane];
    }
    double sum = ((partial[0] + partial[4]) + (partial[1] + partial[5])) +
                 ((partial[2] + partial[6]) + (partial[3] + partial[7]));
    for (; c < columns; ++c) sum += static_cast<double>(row[c]) * x[c];
    out[r] += sum;
  }
}

void addPoseBlendShapes(const PoseDirections& directions, const double* features, double* out) {
  dotRowsAdd(directions.data(), directions.rows(), directions.cols(), features, out);
}

}  // namespace forward_detail

BodyParameters BodyParameters::restPose(const BodyModel& model) {
  BodyParameters parameters;
  parameters.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
  parameters.pose = Eigen::VectorXd::Zero(3 * model.numJoints());
  return parameters;
}

BodyState<double> evaluateBody(const BodyModel& model, const BodyParameters& parameters,
                               const ForwardOptions& options) {
  if (parameters.pose.size() != 3 * model.numJoints()) {
    throw Error("evaluateBody: pose has " + std::to_string(parameters.pose.size()) +
                " values but the model's " + std::to_string(model.numJoints()) + " joints need " +
                std::to_string(3 * model.numJoints()));
  }
  if (!parameters.shape.allFinite() || !parameters.pose.allFinite() ||
      !parameters.translation.allFinite() || !std::isfinite(parameters.scale)) {
    throw Error("evaluateBody: a shape, pose, translation or scale value is not finite");
  }
  BodyState<double> state;
  evaluateBody<double>(model, parameters.shape.data(), static_cast<int>(parameters.shape.size()),
                       parameters.pose.data(), parameters.translation.data(), parameters.scale,
                       state, options);
  return state;
}

TriangleMesh posedMesh(const BodyModel& model, const BodyParameters& parameters,
                       const ForwardOptions& options) {
  ForwardOptions with_vertices = options;
  with_vertices.compute_vertices = true;
  TriangleMesh mesh;
  mesh.vertices = evaluateBody(model, parameters, with_vertices).vertices;
  mesh.faces = model.faces;
  return mesh;
}

}  // namespace humanfit
