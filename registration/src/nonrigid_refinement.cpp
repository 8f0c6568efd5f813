// Non-rigid refinement: ICP-style rounds of robust point-to-plane chamfer correspondences,
// each minimised by alternating local/global steps with one sparse Cholesky factorisation
// (see nonrigid_refinement.h for the energy and the scheme).
//
// Point-to-plane terms in the global step: the squared distance of y to the plane through q
// with normal n is (n . (y - q))^2 = min over points t of that plane of ||y - t||^2, so the
// local step projects the current y onto the plane (t = y - n n.(y - q)) and the global step
// pulls y to t. Every term is then isotropic, the three coordinates share one #V by #V
// matrix, and each local/global iteration lowers the (IRLS-weighted) energy.
//
// Not a Ceres problem: local/global iterations reuse one factorisation per round, which a
// Levenberg-Marquardt solve over positions and rotations cannot (docs/performance.md).
#include "humanfit/registration/nonrigid_refinement.h"

#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/robust_loss.h"
#include "nonrigid_regularizers.h"

namespace humanfit {
namespace {

using nonrigid::MeshGraph;
using nonrigid::SparseMatrix;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void requireNonNegative(const std::string& name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw Error("non-rigid refinement: option " + name + " must be finite and >= 0, got " + number(value));
  }
}

void validateDataTerm(const std::string& name, const NonrigidDataTerm& term) {
  requireNonNegative(name + ".weight", term.weight);
  if (!std::isfinite(term.sigma) || term.sigma <= 0.0) {
    throw Error("non-rigid refinement: option " + name + ".sigma must be a positive number of metres, got " +
                number(term.sigma));
  }
}

void validateInputs(const TriangleMesh& start, const PointCloud& scan) {
  const std::string where = "non-rigid refinement: ";
  if (start.numVertices() < 3) {
    throw Error(where + "the start mesh needs at least 3 vertices, it has " + std::to_string(start.numVertices()));
  }
  if (start.numFaces() < 1) throw Error(where + "the start mesh has no faces");
  requireValidMesh(start, where + "start mesh ");
  if (scan.numPoints() < 1) throw Error(where + "the scan has no points");
  requireFiniteRows(scan.points, where, "scan point");
  if (!scan.hasNormals()) {
    throw Error(where +
                "the scan has no normals; estimate and orient them (out of the body) first "
                "(fitting/normal_estimation.h, normal_orientation.h)");
  }
  if (scan.normals.rows() != scan.points.rows()) {
    throw Error(where + "the scan has " + std::to_string(scan.normals.rows()) + " normals for " +
                std::to_string(scan.numPoints()) + " points");
  }
  for (int i = 0; i < scan.numPoints(); ++i) {
    const double length = scan.normals.row(i).norm();
    if (!std::isfinite(length) || length < 1e-12) {
      throw Error(where + "scan normal " + std::to_string(i) + " is not a finite non-zero vector");
    }
  }
}

// One direction's pairs of a round: the point-to-plane targets' planes and IRLS weights.
struct PlanePairs {
  std::vector<int> index;  // model vertex (model to scan) or scan point (scan to model)
  std::vector<Eigen::Vector3d> plane_point, plane_normal;
  std::vector<double> weight;  // normalised data weight times rho'(r^2)
  // scan to model only: the face corners and barycentric weights of the model point
  std::vector<Eigen::Vector3i> corners;
  std::vector<Eigen::Vector3d> barycentric;
};

Eigen::Vector3d modelPoint(const PlanePairs& pairs, size_t k, const Points& x) {
  const Eigen::Vector3i& c = pairs.corners[k];
  const Eigen::Vector3d& b = pairs.barycentric[k];
  return b[0] * x.row(c[0]).transpose() + b[1] * x.row(c[1]).transpose() + b[2] * x.row(c[2]).transpose();
}

double pointToPlane(const PlanePairs& pairs, size_t k, const Eigen::Vector3d& y) {
  return pairs.plane_normal[k].dot(y - pairs.plane_point[k]);
}

// sum over pairs of scale * rho(r^2) at positions x.
double dataEnergy(const PlanePairs& pairs, bool scan_to_model, const Points& x, const RobustLoss& loss, double scale) {
  double energy = 0.0, out[3];
  for (size_t k = 0; k < pairs.index.size(); ++k) {
    const Eigen::Vector3d y =
        scan_to_model ? modelPoint(pairs, k, x) : Eigen::Vector3d(x.row(pairs.index[k]).transpose());
    const double r = pointToPlane(pairs, k, y);
    loss.evaluateSquared(r * r, out);
    energy += scale * out[0];
  }
  return energy;
}

}  // namespace

void validateNonrigidOptions(const NonrigidOptions& options) {
  if (options.rounds < 1)
    throw Error("non-rigid refinement: option rounds must be >= 1, got " + std::to_string(options.rounds));
  if (options.iterations_per_round < 1) {
    throw Error("non-rigid refinement: option iterations_per_round must be >= 1, got " +
                std::to_string(options.iterations_per_round));
  }
  validateDataTerm("scan_to_model", options.scan_to_model);
  validateDataTerm("model_to_scan", options.model_to_scan);
  if (!std::isfinite(options.normal_threshold_degrees) || options.normal_threshold_degrees <= 0.0 ||
      options.normal_threshold_degrees > 180.0) {
    throw Error("non-rigid refinement: option normal_threshold_degrees must be in (0, 180], got " +
                number(options.normal_threshold_degrees));
  }
  requireNonNegative("max_model_to_scan_distance", options.max_model_to_scan_distance);
  requireNonNegative("unpaired_anchor_weight", options.unpaired_anchor_weight);
  requireNonNegative("arap_weight", options.arap_weight);
  requireNonNegative("laplacian_weight", options.laplacian_weight);
  requireNonNegative("edge_weight", options.edge_weight);
  requireNonNegative("proximal_weight", options.proximal_weight);
  if (!std::isfinite(options.stiffness_start) || options.stiffness_start < 1.0) {
    throw Error("non-rigid refinement: option stiffness_start must be finite and >= 1, got " +
                number(options.stiffness_start));
  }
  if (options.num_threads < 1) {
    throw Error("non-rigid refinement: option num_threads must be >= 1, got " + std::to_string(options.num_threads));
  }
  if (options.arap_weight == 0.0 && options.laplacian_weight == 0.0 && options.edge_weight == 0.0 &&
      options.proximal_weight == 0.0) {
    throw Error(
        "non-rigid refinement: arap_weight, laplacian_weight, edge_weight and proximal_weight are all 0; "
        "the problem is then ill-posed (give proximal_weight > 0 at least)");
  }
}

std::string NonrigidResult::summary() const {
  std::ostringstream out;
  char line[512];
  for (size_t r = 0; r < rounds.size(); ++r) {
    const NonrigidRoundReport& round = rounds[r];
    std::snprintf(line, sizeof(line),
                  "round %zu: cost %.4g (data %.4g, regularisers %.4g x%.3g), scan-to-model %.3f mm, "
                  "pairs %d scan->model %d model->scan, %.3f s (correspondences %.3f, factor %.3f, iterations %.3f)\n",
                  r + 1, round.cost, round.data_cost, round.regularizer_cost, round.regularizer_scale,
                  1000.0 * round.mean_scan_to_model_distance, round.scan_to_model_pairs, round.model_to_scan_pairs,
                  round.seconds, round.correspondence_seconds, round.factorization_seconds, round.iteration_seconds);
    out << line;
  }
  std::snprintf(line, sizeof(line), "non-rigid refinement: %zu rounds, final scan-to-model %.3f mm, %.3f s",
                rounds.size(), 1000.0 * final_mean_scan_to_model_distance, seconds);
  out << line;
  return out.str();
}

namespace {

// What every round of a refinement reads: the scan, its search structure, the losses, the
// per-pair scales and the template's graph.
struct RefinementSetup {
  RefinementSetup(const TriangleMesh& start, const PointCloud& scan, const Triangles& scan_faces,
                  const Points& scan_face_normals, const NonrigidOptions& options)
      : start(start),
        scan(scan),
        scan_face_normals(scan_face_normals),
        options(options),
        num_vertices(start.numVertices()),
        num_points(scan.numPoints()),
        scan_normals(scan.normals.rowwise().normalized()),
        scan_to_model_loss(makeRobustLoss(options.scan_to_model.loss, options.scan_to_model.sigma)),
        model_to_scan_loss(makeRobustLoss(options.model_to_scan.loss, options.model_to_scan.sigma)),
        cos_threshold(std::cos(options.normal_threshold_degrees * M_PI / 180.0)),
        max_support_squared(options.max_model_to_scan_distance * options.max_model_to_scan_distance),
        // The weights over the number of terms (dropped pairs count as zero).
        scan_to_model_scale(options.scan_to_model.weight / num_points),
        model_to_scan_scale(options.model_to_scan.weight / num_vertices),
        graph(nonrigid::buildMeshGraph(start)),
        laplacian_rest(graph.umbrella_gram * graph.rest),
        identity(num_vertices, num_vertices) {
    identity.setIdentity();
    if (scan_faces.rows() > 0) {
      TriangleMesh scan_mesh;
      scan_mesh.vertices = scan.points;
      scan_mesh.faces = scan_faces;
      scan_surface = std::make_unique<MeshClosestPoint>(scan_mesh);
    } else {
      scan_tree = std::make_unique<KdTree>(scan.points);
    }
  }

  const TriangleMesh& start;
  const PointCloud& scan;
  const Points& scan_face_normals;
  const NonrigidOptions& options;
  const int num_vertices, num_points;
  const Points scan_normals;
  const RobustLoss scan_to_model_loss, model_to_scan_loss;
  const double cos_threshold, max_support_squared;
  const double scan_to_model_scale, model_to_scan_scale;
  const MeshGraph graph;
  const Points laplacian_rest;
  SparseMatrix identity;  // #V by #V, the proximal term's matrix
  // Model-to-scan targets: the scan's surface when it has faces, else its points.
  std::unique_ptr<MeshClosestPoint> scan_surface;
  std::unique_ptr<KdTree> scan_tree;
};

// A round's term weights: the regularisers' annealed from stiffness_start times their
// weight (first round) to their weight (last), each over its number of terms.
struct RoundCoefficients {
  RoundCoefficients(const RefinementSetup& setup, int round) {
    const NonrigidOptions& options = setup.options;
    const double t = options.rounds > 1 ? static_cast<double>(round) / (options.rounds - 1) : 1.0;
    regularizer_scale = std::pow(options.stiffness_start, 1.0 - t);
    arap = regularizer_scale * options.arap_weight / std::max(1, setup.graph.numHalfEdges());
    edge = regularizer_scale * options.edge_weight / std::max(1, static_cast<int>(setup.graph.edges.size()));
    laplacian = regularizer_scale * options.laplacian_weight / setup.num_vertices;
    proximal = options.proximal_weight / setup.num_vertices;
    anchor = options.unpaired_anchor_weight / setup.num_vertices;
  }
  double regularizer_scale, arap, edge, laplacian, proximal, anchor;
};

// Scan point -> closest point of the mesh x, kept where the normals agree; IRLS weights at
// the current residuals.
PlanePairs scanToModelPairs(const RefinementSetup& setup, const Points& x, const std::vector<SurfacePoint>& closest) {
  PlanePairs pairs;
  const Triangles& faces = setup.start.faces;
  const Points face_normals = faceNormals(x, faces);
  double out[3];
  for (int s = 0; s < setup.num_points; ++s) {
    const int face = closest[s].face;
    const Eigen::Vector3d normal = face_normals.row(face).transpose();
    if (normal.dot(setup.scan_normals.row(s).transpose()) < setup.cos_threshold || normal.squaredNorm() == 0.0)
      continue;
    pairs.index.push_back(s);
    pairs.plane_point.push_back(setup.scan.points.row(s).transpose());
    pairs.plane_normal.push_back(normal);
    pairs.corners.push_back(faces.row(face).transpose());
    pairs.barycentric.push_back(closest[s].barycentric);
    const double r = normal.dot(closest[s].point - setup.scan.points.row(s).transpose());
    setup.scan_to_model_loss.evaluateSquared(r * r, out);
    pairs.weight.push_back(setup.scan_to_model_scale * out[1]);
  }
  return pairs;
}

// Vertex of x -> closest scan point (or surface point), kept where the normals agree and,
// with max_model_to_scan_distance, where it is near enough.
PlanePairs modelToScanPairs(const RefinementSetup& setup, const Points& x) {
  PlanePairs pairs;
  const Points normals = vertexNormals(x, setup.start.faces);
  Eigen::VectorXi nearest;
  std::vector<SurfacePoint> on_scan;
  if (setup.scan_surface) {
    setup.scan_surface->closestAll(x, on_scan);
  } else {
    nearest = setup.scan_tree->nearestIndices(x);
  }
  double out[3];
  for (int i = 0; i < setup.num_vertices; ++i) {
    const Eigen::Vector3d point =
        setup.scan_surface ? on_scan[i].point : Eigen::Vector3d(setup.scan.points.row(nearest[i]).transpose());
    const Eigen::Vector3d normal = setup.scan_surface
                                       ? Eigen::Vector3d(setup.scan_face_normals.row(on_scan[i].face).transpose())
                                       : Eigen::Vector3d(setup.scan_normals.row(nearest[i]).transpose());
    if (normals.row(i).dot(normal.transpose()) < setup.cos_threshold || normals.row(i).squaredNorm() == 0.0 ||
        normal.squaredNorm() == 0.0) {
      continue;
    }
    if (setup.max_support_squared > 0.0 && (x.row(i).transpose() - point).squaredNorm() > setup.max_support_squared) {
      continue;
    }
    pairs.index.push_back(i);
    pairs.plane_point.push_back(point);
    pairs.plane_normal.push_back(normal);
    const double r = normal.dot(x.row(i).transpose() - point);
    setup.model_to_scan_loss.evaluateSquared(r * r, out);
    pairs.weight.push_back(setup.model_to_scan_scale * out[1]);
  }
  return pairs;
}

// The vertices in no data pair of the round.
std::vector<int> unpairedVertices(int num_vertices, const PlanePairs& scan_pairs, const PlanePairs& model_pairs) {
  std::vector<bool> paired(num_vertices, false);
  for (const auto& corners : scan_pairs.corners) {
    for (int a = 0; a < 3; ++a) paired[corners[a]] = true;
  }
  for (int i : model_pairs.index) paired[i] = true;
  std::vector<int> unpaired;
  for (int i = 0; i < num_vertices; ++i) {
    if (!paired[i]) unpaired.push_back(i);
  }
  return unpaired;
}

// The round's system matrix: data + regularisers + proximal term, and the anchor of the
// unpaired vertices.
SparseMatrix systemMatrix(const RefinementSetup& setup, const RoundCoefficients& c, const PlanePairs& scan_pairs,
                          const PlanePairs& model_pairs, const std::vector<int>& unpaired) {
  const int n = setup.num_vertices;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * scan_pairs.index.size() + model_pairs.index.size() + unpaired.size());
  for (size_t k = 0; k < scan_pairs.index.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        triplets.emplace_back(scan_pairs.corners[k][a], scan_pairs.corners[k][b],
                              scan_pairs.weight[k] * scan_pairs.barycentric[k][a] * scan_pairs.barycentric[k][b]);
      }
    }
  }
  for (size_t k = 0; k < model_pairs.index.size(); ++k) {
    triplets.emplace_back(model_pairs.index[k], model_pairs.index[k], model_pairs.weight[k]);
  }
  for (int i : unpaired) triplets.emplace_back(i, i, c.anchor);
  SparseMatrix data_matrix(n, n);
  data_matrix.setFromTriplets(triplets.begin(), triplets.end());
  return data_matrix + (2.0 * c.arap + c.edge) * setup.graph.laplacian + c.laplacian * setup.graph.umbrella_gram +
         c.proximal * setup.identity;
}

// The local step at x: the right-hand side of the global step (plane projections of the
// data pairs, best rotations, edge directions, the proximal and anchor targets).
void localStep(const RefinementSetup& setup, const RoundCoefficients& c, const PlanePairs& scan_pairs,
               const PlanePairs& model_pairs, const std::vector<int>& unpaired, const Points& round_start,
               const Points& x, std::vector<Eigen::Matrix3d>& rotations, Points& b) {
  const int threads = setup.options.num_threads;
  b = c.proximal * round_start + c.laplacian * setup.laplacian_rest;
  for (int i : unpaired) b.row(i) += c.anchor * setup.start.vertices.row(i);
  for (size_t k = 0; k < scan_pairs.index.size(); ++k) {
    const Eigen::Vector3d y = modelPoint(scan_pairs, k, x);
    const Eigen::Vector3d target = y - scan_pairs.plane_normal[k] * pointToPlane(scan_pairs, k, y);
    for (int a = 0; a < 3; ++a) {
      b.row(scan_pairs.corners[k][a]) += (scan_pairs.weight[k] * scan_pairs.barycentric[k][a]) * target.transpose();
    }
  }
  for (size_t k = 0; k < model_pairs.index.size(); ++k) {
    const Eigen::Vector3d y = x.row(model_pairs.index[k]).transpose();
    const Eigen::Vector3d target = y - model_pairs.plane_normal[k] * pointToPlane(model_pairs, k, y);
    b.row(model_pairs.index[k]) += model_pairs.weight[k] * target.transpose();
  }
  if (c.arap > 0.0) {
    Points arap_b;
    nonrigid::fitRotations(setup.graph, x, rotations, threads);
    nonrigid::arapRightHandSide(setup.graph, rotations, arap_b, threads);
    b += c.arap * arap_b;
  }
  if (c.edge > 0.0) {
    Points edge_b;
    nonrigid::edgeRightHandSide(setup.graph, x, edge_b, threads);
    b += c.edge * edge_b;
  }
}

// The regularisers' energy at x, with the best rotations.
double regularizerEnergy(const RefinementSetup& setup, const RoundCoefficients& c, const Points& x,
                         std::vector<Eigen::Matrix3d>& rotations) {
  double energy = 0.0;
  if (c.arap > 0.0) {
    nonrigid::fitRotations(setup.graph, x, rotations, setup.options.num_threads);
    energy += c.arap * nonrigid::arapEnergy(setup.graph, x, rotations);
  }
  if (c.edge > 0.0) energy += c.edge * nonrigid::edgeEnergy(setup.graph, x);
  if (c.laplacian > 0.0) energy += c.laplacian * nonrigid::laplacianEnergy(setup.graph, x);
  return energy;
}

double meanDistance(const std::vector<SurfacePoint>& closest) {
  double sum = 0.0;
  for (const SurfacePoint& point : closest) sum += std::sqrt(point.squared_distance);
  return sum / static_cast<double>(closest.size());
}

// The refinement against scan points with normals and, when scan_faces is not empty, the
// scan's surface (model-to-scan pairs then go to its closest points, with the given
// per-face unit normals scan_face_normals). Inputs are validated by the callers.
NonrigidResult refine(const TriangleMesh& start, const PointCloud& scan, const Triangles& scan_faces,
                      const Points& scan_face_normals, const NonrigidOptions& options, const ProgressCallback& progress,
                      Clock::time_point begin) {
  const std::string stage = "non-rigid refinement";
  if (progress) progress(stage, 0.0);
  const RefinementSetup setup(start, scan, scan_faces, scan_face_normals, options);
  MeshClosestPoint surface(start);
  Points x = start.vertices;
  std::vector<Eigen::Matrix3d> rotations(setup.num_vertices, Eigen::Matrix3d::Identity());
  std::vector<SurfacePoint> closest;
  Points b(setup.num_vertices, 3);
  Eigen::SimplicialLLT<SparseMatrix> cholesky;
  Eigen::Index analysed_non_zeros = 0;
  NonrigidResult result;
  for (int round = 0; round < options.rounds; ++round) {
    const Clock::time_point round_begin = Clock::now();
    NonrigidRoundReport report;
    const RoundCoefficients coefficients(setup, round);
    report.regularizer_scale = coefficients.regularizer_scale;

    // Correspondences for the current mesh, with IRLS weights at the current residuals.
    if (round > 0) surface.update(x);
    surface.closestAll(scan.points, closest);
    report.mean_scan_to_model_distance = meanDistance(closest);
    const PlanePairs scan_pairs =
        options.scan_to_model.weight > 0.0 ? scanToModelPairs(setup, x, closest) : PlanePairs();
    const PlanePairs model_pairs = options.model_to_scan.weight > 0.0 ? modelToScanPairs(setup, x) : PlanePairs();
    report.scan_to_model_pairs = static_cast<int>(scan_pairs.index.size());
    report.model_to_scan_pairs = static_cast<int>(model_pairs.index.size());
    report.correspondence_seconds = secondsSince(round_begin);

    const Clock::time_point factorization_begin = Clock::now();
    // Vertices in no data pair this round are held at their start (the fit) by the anchor.
    const std::vector<int> unpaired =
        coefficients.anchor > 0.0 ? unpairedVertices(setup.num_vertices, scan_pairs, model_pairs) : std::vector<int>();
    const SparseMatrix system = systemMatrix(setup, coefficients, scan_pairs, model_pairs, unpaired);
    // The pattern is the same every round (the data couple only neighbours, which L holds),
    // so the fill-reducing ordering and symbolic factorisation are computed once.
    // (The non-zero count guards that assumption: a changed pattern is analysed afresh.)
    if (round == 0 || system.nonZeros() != analysed_non_zeros) {
      cholesky.analyzePattern(system);
      analysed_non_zeros = system.nonZeros();
    }
    cholesky.factorize(system);
    if (cholesky.info() != Eigen::Success) {
      throw Error("non-rigid refinement: the system matrix of round " + std::to_string(round + 1) +
                  " is not positive definite (vertices the data and regularisers leave free); "
                  "raise proximal_weight (now " +
                  number(options.proximal_weight) + ")");
    }
    report.factorization_seconds = secondsSince(factorization_begin);

    const Clock::time_point iterations_begin = Clock::now();
    const Points round_start = x;
    for (int iteration = 0; iteration < options.iterations_per_round; ++iteration) {
      localStep(setup, coefficients, scan_pairs, model_pairs, unpaired, round_start, x, rotations, b);
      const Eigen::MatrixXd solution = cholesky.solve(Eigen::MatrixXd(b));  // the global step
      if (!solution.allFinite()) {
        throw Error("non-rigid refinement: the solve of round " + std::to_string(round + 1) +
                    " gave non-finite positions; raise proximal_weight (now " + number(options.proximal_weight) + ")");
      }
      x = solution;
    }
    report.iteration_seconds = secondsSince(iterations_begin);

    // The energy reached, with this round's correspondences and the best rotations.
    report.data_cost = dataEnergy(scan_pairs, true, x, setup.scan_to_model_loss, setup.scan_to_model_scale) +
                       dataEnergy(model_pairs, false, x, setup.model_to_scan_loss, setup.model_to_scan_scale);
    report.regularizer_cost = regularizerEnergy(setup, coefficients, x, rotations);
    report.cost = report.data_cost + report.regularizer_cost;
    report.seconds = secondsSince(round_begin);
    result.rounds.push_back(report);
    if (progress) progress(stage, static_cast<double>(round + 1) / options.rounds);
  }

  surface.update(x);
  surface.closestAll(scan.points, closest);
  result.final_mean_scan_to_model_distance = meanDistance(closest);
  result.mesh.vertices = x;
  result.mesh.faces = start.faces;
  result.mesh.normals = vertexNormals(x, start.faces);
  result.seconds = secondsSince(begin);
  return result;
}

}  // namespace

NonrigidResult refineNonrigid(const TriangleMesh& start, const PointCloud& scan, const NonrigidOptions& options,
                              const ProgressCallback& progress) {
  const Clock::time_point begin = Clock::now();
  validateNonrigidOptions(options);
  validateInputs(start, scan);
  return refine(start, scan, Triangles(0, 3), Points(0, 3), options, progress, begin);
}

NonrigidResult refineNonrigid(const TriangleMesh& start, const TriangleMesh& scan_mesh, const NonrigidOptions& options,
                              const ProgressCallback& progress) {
  const Clock::time_point begin = Clock::now();
  validateNonrigidOptions(options);
  const std::string where = "non-rigid refinement: ";
  if (scan_mesh.numFaces() < 1) throw Error(where + "the scan mesh has no faces (pass a PointCloud for a point scan)");
  requireFaceIndicesInRange(scan_mesh.faces, scan_mesh.numVertices(), where + "scan mesh ");
  requireFiniteRows(scan_mesh.vertices, where, "scan point");
  PointCloud scan;
  scan.points = scan_mesh.vertices;
  Points face_normals = faceNormals(scan_mesh.vertices, scan_mesh.faces);
  if (scan_mesh.hasNormals()) {
    scan.normals = scan_mesh.normals;
    validateInputs(start, scan);
    // Each face's normal turned to agree with its corners' vertex normals (out of the body).
    for (int f = 0; f < scan_mesh.numFaces(); ++f) {
      Eigen::RowVector3d corners = Eigen::RowVector3d::Zero();
      for (int k = 0; k < 3; ++k) corners += scan.normals.row(scan_mesh.faces(f, k)).normalized();
      if (face_normals.row(f).dot(corners) < 0.0) face_normals.row(f) *= -1.0;
    }
  } else {
    scan.normals = vertexNormals(scan_mesh.vertices, scan_mesh.faces);
    for (int i = 0; i < scan.numPoints(); ++i) {
      if (scan.normals.row(i).squaredNorm() == 0.0) {
        throw Error(where + "scan mesh vertex " + std::to_string(i) +
                    " is in no face of non-zero area, so it has no normal; remove unreferenced vertices or give "
                    "vertex normals");
      }
    }
    validateInputs(start, scan);
  }
  return refine(start, scan, scan_mesh.faces, face_normals, options, progress, begin);
}

}  // namespace humanfit
