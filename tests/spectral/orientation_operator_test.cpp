// The orientation operator g -> <n x grad f, grad g> (orientation_operator.h): exact values
// for linear functions on a flat mesh, its sign under a mirror image and the normals' side,
// invariance under rotation and the faces' winding, and the errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdlib>

#include "humanfit/core/error.h"
#include "humanfit/spectral/functional_map.h"
#include "humanfit/spectral/orientation_operator.h"
#include "spectral/test_meshes.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

Points constantNormals(int count, const Eigen::RowVector3d& normal) { return normal.replicate(count, 1); }

Triangles reversedWinding(const Triangles& faces) {
  Triangles reversed = faces;
  reversed.col(1) = faces.col(2);
  reversed.col(2) = faces.col(1);
  return reversed;
}

// Columns 1, x, y of a mesh's vertices.
Eigen::MatrixXd linearFunctions(const Points& vertices) {
  Eigen::MatrixXd functions(vertices.rows(), 3);
  functions.col(0).setOnes();
  functions.col(1) = vertices.col(0);
  functions.col(2) = vertices.col(1);
  return functions;
}

// On the plane z = 0 with normal +z: n x grad x = +y and n x grad y = -x, so
// integral of 1 * <n x grad x, grad y> = area and integral of 1 * <n x grad y, grad x> = -area.
TEST(OrientationOperator, LinearFunctionsOnAPlaneGiveTheAreaWithTheTurnsSign) {
  const TriangleMesh plane = test::rectangle(2.0, 1.0, 6, 4);
  const Eigen::MatrixXd basis = linearFunctions(plane.vertices);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(plane.numFaces());
  const TriangleGradients up(plane.vertices, plane.faces, ones, constantNormals(plane.numVertices(), {0, 0, 1}));
  const Eigen::MatrixXd along_x = up.orientationOperator(basis, basis.col(1));
  const Eigen::MatrixXd along_y = up.orientationOperator(basis, basis.col(2));
  EXPECT_NEAR(along_x(0, 2), 2.0, 1e-12);          // <y, grad y> = 1 over area 2
  EXPECT_NEAR(along_x(0, 1), 0.0, 1e-12);          // <y, grad x> = 0
  EXPECT_NEAR(along_y(0, 1), -2.0, 1e-12);         // <-x, grad x> = -1
  EXPECT_NEAR(along_x.col(0).norm(), 0.0, 1e-12);  // constants have no gradient

  // Normals on the other side turn the gradient the other way; the winding does not matter.
  const TriangleGradients down(plane.vertices, plane.faces, ones, constantNormals(plane.numVertices(), {0, 0, -1}));
  EXPECT_NEAR((down.orientationOperator(basis, basis.col(1)) + along_x).norm(), 0.0, 1e-12);
  const TriangleGradients rewound(plane.vertices, reversedWinding(plane.faces), ones,
                                  constantNormals(plane.numVertices(), {0, 0, 1}));
  EXPECT_NEAR((rewound.orientationOperator(basis, basis.col(1)) - along_x).norm(), 0.0, 1e-12);

  // Face weights scale each triangle's area (a point cloud's triangles count 1/3 per 1-ring).
  const TriangleGradients halved(plane.vertices, plane.faces, Eigen::VectorXd::Constant(plane.numFaces(), 0.5),
                                 constantNormals(plane.numVertices(), {0, 0, 1}));
  EXPECT_NEAR(halved.orientationOperator(basis, basis.col(1))(0, 2), 1.0, 1e-12);
}

// In the hat basis (identity), the operator of a shape and of its rotated copy agree, and
// the mirror image's is the negative: what lets the functional map tell the two apart.
TEST(OrientationOperator, AMirrorImageNegatesItAndARotationKeepsIt) {
  const TriangleMesh sphere = test::icosphere(1);
  const int n = sphere.numVertices();
  const Eigen::MatrixXd hats = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd f(n);
  for (int v = 0; v < n; ++v) {
    const Eigen::RowVector3d p = sphere.vertices.row(v);
    f[v] = p.z() + 0.3 * p.x() * p.x() * p.y() + 0.2 * p.x();
  }
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(sphere.numFaces());
  // Outward normals of the unit sphere are the positions themselves.
  const TriangleGradients original(sphere.vertices, sphere.faces, ones, sphere.vertices);
  const Eigen::MatrixXd reference = original.orientationOperator(hats, f);
  ASSERT_GT(reference.norm(), 1.0);

  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Points rotated = sphere.vertices * rotation.transpose();
  const TriangleGradients turned(rotated, sphere.faces, ones, rotated);
  EXPECT_LT((turned.orientationOperator(hats, f) - reference).norm(), 1e-12 * reference.norm());

  Points mirrored = sphere.vertices;
  mirrored.col(0) *= -1;
  const TriangleGradients mirror(mirrored, reversedWinding(sphere.faces), ones, mirrored);
  EXPECT_LT((mirror.orientationOperator(hats, f) + reference).norm(), 1e-12 * reference.norm());
}

TEST(OrientationOperator, OrientationOperatorsScaleEachFunctionToUnitMassNorm) {
  const TriangleMesh plane = test::rectangle(2.0, 1.0, 6, 4);
  const Eigen::MatrixXd basis = linearFunctions(plane.vertices);
  const TriangleGradients up(plane.vertices, plane.faces, Eigen::VectorXd::Ones(plane.numFaces()),
                             constantNormals(plane.numVertices(), {0, 0, 1}));
  SparseMatrix mass(plane.numVertices(), plane.numVertices());
  mass.setIdentity();
  mass *= 0.25;
  const Eigen::MatrixXd functions = 3.0 * basis.rightCols(1);  // 3 y
  const std::vector<Eigen::MatrixXd> operators = orientationOperators(up, basis, mass, functions);
  ASSERT_EQ(operators.size(), 1u);
  const double norm = std::sqrt(0.25 * functions.squaredNorm());
  EXPECT_NEAR(operators[0](0, 1), -2.0 * 3.0 / norm, 1e-12);
}

TEST(OrientationOperator, RefusesMismatchedSizesAndFacesOutOfRange) {
  const TriangleMesh plane = test::rectangle(1.0, 1.0, 2, 2);
  const Points normals = constantNormals(plane.numVertices(), {0, 0, 1});
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(plane.numFaces());
  EXPECT_THROW(TriangleGradients(plane.vertices, plane.faces, Eigen::VectorXd::Ones(2), normals), Error);
  EXPECT_THROW(TriangleGradients(plane.vertices, plane.faces, ones, normals.topRows(2)), Error);
  Triangles bad = plane.faces;
  bad(1, 2) = plane.numVertices();
  try {
    TriangleGradients(plane.vertices, bad, ones, normals);
    FAIL() << "a face index out of range was accepted";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("TriangleGradients: face 1 refers to vertex 9 but there are 9 vertices"));
  }
  const TriangleGradients gradients(plane.vertices, plane.faces, ones, normals);
  EXPECT_THROW(gradients.orientationOperator(Eigen::MatrixXd::Ones(3, 2), Eigen::VectorXd::Ones(9)), Error);
}

TEST(OrientationOperator, TheFunctionalMapAsksForItsOperators) {
  Eigenbasis basis;
  basis.eigenvalues = Eigen::VectorXd::LinSpaced(3, 0, 2);
  basis.eigenvectors = Eigen::MatrixXd::Identity(4, 3);
  SparseMatrix mass(4, 4);
  mass.setIdentity();
  const Eigen::MatrixXd descriptors = Eigen::MatrixXd::Ones(4, 2);
  FunctionalMapOptions options;
  options.orientation_weight = 0.1;
  try {
    estimateFunctionalMap(basis, mass, 1, descriptors, basis, mass, 1, descriptors, options);
    FAIL() << "orientation_weight > 0 without operators was accepted";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("needs the orientation operators"));
  }
  OrientationOperatorPairs one_pair;
  one_pair.source = one_pair.target = {Eigen::MatrixXd::Identity(3, 3)};
  try {
    estimateFunctionalMap(basis, mass, 1, descriptors, basis, mass, 1, descriptors, options, nullptr, &one_pair);
    FAIL() << "one operator pair for two descriptors was accepted";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("for 2 descriptor columns"));
  }
  OrientationOperatorPairs wrong_size;
  wrong_size.source = wrong_size.target = {Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(2, 2)};
  EXPECT_THROW(
      estimateFunctionalMap(basis, mass, 1, descriptors, basis, mass, 1, descriptors, options, nullptr, &wrong_size),
      Error);
}

// The dense solve against the least-squares problem written out with explicit Kronecker
// products: || C B - A ||^2 + w sum_d || C X_d / s_d - Y_d C / s_d ||^2, operators not
// symmetric.
TEST(OrientationOperator, TheFunctionalMapMinimisesTheOrientationTermExactly) {
  const int ks = 3, kt = 4, d = 5;
  auto identityBasis = [](int k) {
    Eigenbasis basis;
    basis.eigenvalues = Eigen::VectorXd::LinSpaced(k, 0, k - 1);
    basis.eigenvectors = Eigen::MatrixXd::Identity(k, k);
    return basis;
  };
  auto identityMass = [](int k) {
    SparseMatrix mass(k, k);
    mass.setIdentity();
    return mass;
  };
  std::srand(3);
  const Eigen::MatrixXd source_descriptors = Eigen::MatrixXd::Random(ks, d);
  const Eigen::MatrixXd target_descriptors = Eigen::MatrixXd::Random(kt, d);
  OrientationOperatorPairs operators;
  for (int f = 0; f < d; ++f) {
    operators.source.push_back(Eigen::MatrixXd::Random(ks, ks));
    operators.target.push_back(Eigen::MatrixXd::Random(kt, kt));
  }
  FunctionalMapOptions options;
  options.laplacian_commutativity_weight = 0;
  options.descriptor_commutativity_weight = 0;
  options.orientation_weight = 0.7;
  FunctionalMapSummary summary;
  const Eigen::MatrixXd c =
      estimateFunctionalMap(identityBasis(ks), identityMass(ks), 1, source_descriptors, identityBasis(kt),
                            identityMass(kt), 1, target_descriptors, options, &summary, &operators);

  const Eigen::MatrixXd a = source_descriptors.colwise().normalized();
  const Eigen::MatrixXd b = target_descriptors.colwise().normalized();
  auto kron = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    Eigen::MatrixXd result(x.rows() * y.rows(), x.cols() * y.cols());
    for (int i = 0; i < x.rows(); ++i) {
      for (int j = 0; j < x.cols(); ++j) result.block(i * y.rows(), j * y.cols(), y.rows(), y.cols()) = x(i, j) * y;
    }
    return result;
  };
  const int n = ks * kt;
  Eigen::MatrixXd rows = kron(b.transpose(), Eigen::MatrixXd::Identity(ks, ks));
  Eigen::VectorXd values = Eigen::Map<const Eigen::VectorXd>(a.data(), a.size());
  for (int f = 0; f < d; ++f) {
    const double scale = 0.5 * (operators.source[f].norm() + operators.target[f].norm());
    const Eigen::MatrixXd term = std::sqrt(options.orientation_weight) / scale *
                                 (kron(operators.target[f].transpose(), Eigen::MatrixXd::Identity(ks, ks)) -
                                  kron(Eigen::MatrixXd::Identity(kt, kt), operators.source[f]));
    rows.conservativeResize(rows.rows() + n, Eigen::NoChange);
    rows.bottomRows(n) = term;
    values.conservativeResize(values.size() + n);
    values.tail(n).setZero();
  }
  const Eigen::VectorXd expected = rows.colPivHouseholderQr().solve(values);
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(c.data(), n) - expected).norm(), 1e-9 * expected.norm());
  const double energy = (rows * expected - values).squaredNorm();
  EXPECT_NEAR(summary.energy, energy, 1e-9 * energy);

  // Without the term the rows decouple; the energy is then the descriptor term alone.
  options.orientation_weight = 0;
  const Eigen::MatrixXd plain =
      estimateFunctionalMap(identityBasis(ks), identityMass(ks), 1, source_descriptors, identityBasis(kt),
                            identityMass(kt), 1, target_descriptors, options, &summary);
  EXPECT_NEAR(summary.energy, (plain * b - a).squaredNorm(), 1e-12);
}

}  // namespace
}  // namespace humanfit
