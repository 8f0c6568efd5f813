#include "humanfit/bodymodel/forward.h"

#include <cstring>
#include <string>

#include "vector_clones.h"

namespace humanfit {

namespace forward_detail {

HUMANFIT_VECTOR_CLONES
void addLinearCombination(const Eigen::MatrixXd& directions, const double* coefficients, int count, double* out) {
  addLinearCombination<double>(directions, coefficients, count, out);
}

#if defined(__GNUC__)
// The generic skinVertices for double, with its twelve running sums held in three 4-wide
// vectors. GCC 12 keeps the generic loop's sums scalar (they are carried from one weight
// of a vertex to the next, which its vectoriser does not handle; docs/performance.md).
// Same sums, same order.
typedef double Double4 __attribute__((vector_size(4 * sizeof(double))));

HUMANFIT_VECTOR_CLONES
void skinVertices(const SparseMatrixRowMajor& weights, const double* displacements, const double* rest,
                  const double& scale, const double* translation, double* out) {
  for (Eigen::Index i = 0; i < weights.rows(); ++i) {
    Double4 sums[3] = {};
    for (SparseMatrixRowMajor::InnerIterator it(weights, i); it; ++it) {
      const double* displacement = displacements + 12 * it.col();
      const double weight = it.value();
      for (int part = 0; part < 3; ++part) {
        Double4 values;
        std::memcpy(&values, displacement + 4 * part, sizeof(values));
        sums[part] += weight * values;
      }
    }
    double blended[12];
    std::memcpy(blended, sums, sizeof(blended));
    skinPoint(blended, rest + 3 * i, scale, translation, out + 3 * i);
  }
}
#else
void skinVertices(const SparseMatrixRowMajor& weights, const double* displacements, const double* rest,
                  const double& scale, const double* translation, double* out) {
  skinVertices<double>(weights, displacements, rest, scale, translation, out);
}
#endif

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
    throw Error("evaluateBody: pose has " + std::to_string(parameters.pose.size()) + " values but the model's " +
                std::to_string(model.numJoints()) + " joints need " + std::to_string(3 * model.numJoints()));
  }
  if (!parameters.shape.allFinite() || !parameters.pose.allFinite() || !parameters.translation.allFinite() ||
      !std::isfinite(parameters.scale)) {
    throw Error("evaluateBody: a shape, pose, translation or scale value is not finite");
  }
  BodyState<double> state;
  evaluateBody<double>(model, parameters.shape.data(), static_cast<int>(parameters.shape.size()),
                       parameters.pose.data(), parameters.translation.data(), parameters.scale, state, options);
  return state;
}

TriangleMesh posedMesh(const BodyModel& model, const BodyParameters& parameters, const ForwardOptions& options) {
  ForwardOptions with_vertices = options;
  with_vertices.compute_vertices = true;
  TriangleMesh mesh;
  mesh.vertices = evaluateBody(model, parameters, with_vertices).vertices;
  mesh.faces = model.faces;
  return mesh;
}

}  // namespace humanfit
