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
// Why not Ceres: the same energy as a Ceres problem (positions and per-vertex angle-axis
// rotations, autodiff, SPARSE_NORMAL_CHOLESKY with SuiteSparse, 2 threads) took 8.6 s CPU
// (14 s wall on a shared machine) for ONE round of fixed correspondences (6 Levenberg-
// Marquardt iterations) on the 13.4k-vertex default model and a 50k-point scan; this scheme
// does all 8 rounds in 2.2 s CPU (bench_nonrigid).
#include "humanfit/registration/nonrigid_refinement.h"

#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/fitting/fit_correspondences.h"
#include "humanfit/fitting/robust_loss.h"
#include "nonrigid_regularizers.h"

namespace humanfit {
namespace {

using nonrigid::MeshGraph;
using nonrigid::SparseMatrix;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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
  try {
    parseLossType(term.loss);
  } catch (const Error& error) {
    throw Error("non-rigid refinement: option " + name + ".loss: " + error.what());
  }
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
  for (int v = 0; v < start.numVertices(); ++v) {
    if (!start.vertices.row(v).allFinite()) throw Error(where + "start mesh vertex " + std::to_string(v) + " is not finite");
  }
  for (int f = 0; f < start.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int index = start.faces(f, k);
      if (index < 0 || index >= start.numVertices()) {
        throw Error(where + "start mesh face " + std::to_string(f) + " has vertex index " + std::to_string(index) +
                    " outside [0, " + std::to_string(start.numVertices()) + ")");
      }
    }
  }
  if (scan.numPoints() < 1) throw Error(where + "the scan has no points");
  for (int i = 0; i < scan.numPoints(); ++i) {
    if (!scan.points.row(i).allFinite()) throw Error(where + "scan point " + std::to_string(i) + " is not finite");
  }
  if (!scan.hasNormals()) {
    throw Error(where + "the scan has no normals; estimate and orient them (out of the body) first "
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
  std::vector<int> index;              // model vertex (model to scan) or scan point (scan to model)
  std::vector<Eigen::Vector3d> plane_point, plane_normal;
  std::vector<double> weight;          // normalised data weight times rho'(r^2)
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
double dataEnergy(const PlanePairs& pairs, bool scan_to_model, const Points& x, const RobustLoss& loss,
                  double scale) {
  double energy = 0.0, out[3];
  for (size_t k = 0; k < pairs.index.size(); ++k) {
    const Eigen::Vector3d y = scan_to_model ? modelPoint(pairs, k, x) : Eigen::Vector3d(x.row(pairs.index[k]).transpose());
    const double r = pointToPlane(pairs, k, y);
    loss.evaluateSquared(r * r, out);
    energy += scale * out[0];
  }
  return energy;
}

}  // namespace

void validateNonrigidOptions(const NonrigidOptions& options) {
  if (options.rounds < 1) throw Error("non-rigid refinement: option rounds must be >= 1, got " + std::to_string(options.rounds));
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
    throw Error("non-rigid refinement: arap_weight, laplacian_weight, edge_weight and proximal_weight are all 0; "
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

// The refinement against scan points with normals and, when scan_faces is not empty, the
// scan's surface (model-to-scan pairs then go to its closest points, with the given
// per-face unit normals scan_face_normals). Inputs are validated by the callers.
NonrigidResult refine(const TriangleMesh& start, const PointCloud& scan, const Triangles& scan_faces,
                      const Points& scan_face_normals, const NonrigidOptions& options,
                      const ProgressCallback& progress, Clock::time_point begin) {
  const std::string stage = "non-rigid refinement";
  if (progress) progress(stage, 0.0);

  const int num_vertices = start.numVertices(), num_points = scan.numPoints();
  const int threads = options.num_threads;
  const Triangles& faces = start.faces;
  Points scan_normals = scan.normals;
  scan_normals.rowwise().normalize();
  const RobustLoss scan_to_model_loss = makeRobustLoss(options.scan_to_model.loss, options.scan_to_model.sigma);
  const RobustLoss model_to_scan_loss = makeRobustLoss(options.model_to_scan.loss, options.model_to_scan.sigma);
  const double cos_threshold = std::cos(options.normal_threshold_degrees * M_PI / 180.0);
  const double max_support_squared = options.max_model_to_scan_distance * options.max_model_to_scan_distance;
  // Per-pair scales: the weights over the number of terms (dropped pairs count as zero).
  const double scan_to_model_scale = options.scan_to_model.weight / num_points;
  const double model_to_scan_scale = options.model_to_scan.weight / num_vertices;

  const MeshGraph graph = nonrigid::buildMeshGraph(start);
  const int num_half_edges = std::max(1, graph.numHalfEdges());
  const int num_edges = std::max(1, static_cast<int>(graph.edges.size()));
  const SparseMatrix identity = [&] {
    SparseMatrix matrix(num_vertices, num_vertices);
    matrix.setIdentity();
    return matrix;
  }();
  const Points laplacian_rest = graph.umbrella_gram * graph.rest;

  std::unique_ptr<KdTree> scan_tree;
  std::unique_ptr<MeshClosestPoint> scan_surface;
  if (scan_faces.rows() > 0) {
    TriangleMesh scan_mesh;
    scan_mesh.vertices = scan.points;
    scan_mesh.faces = scan_faces;
    scan_surface = std::make_unique<MeshClosestPoint>(scan_mesh);
  } else {
    scan_tree = std::make_unique<KdTree>(scan.points);
  }
  MeshClosestPoint surface(start);
  Points x = start.vertices;
  std::vector<Eigen::Matrix3d> rotations(num_vertices, Eigen::Matrix3d::Identity());
  std::vector<SurfacePoint> closest;

  NonrigidResult result;
  const bool need_scan_to_model = options.scan_to_model.weight > 0.0;
  const bool need_model_to_scan = options.model_to_scan.weight > 0.0;
  Points b(num_vertices, 3), arap_b, edge_b;
  Eigen::SimplicialLLT<SparseMatrix> cholesky;
  Eigen::Index analysed_non_zeros = 0;
  for (int round = 0; round < options.rounds; ++round) {
    const Clock::time_point round_begin = Clock::now();
    NonrigidRoundReport report;
    const double t = options.rounds > 1 ? static_cast<double>(round) / (options.rounds - 1) : 1.0;
    report.regularizer_scale = std::pow(options.stiffness_start, 1.0 - t);
    const double arap_coefficient = report.regularizer_scale * options.arap_weight / num_half_edges;
    const double edge_coefficient = report.regularizer_scale * options.edge_weight / num_edges;
    const double laplacian_coefficient = report.regularizer_scale * options.laplacian_weight / num_vertices;
    const double proximal_coefficient = options.proximal_weight / num_vertices;
    const double anchor_coefficient = options.unpaired_anchor_weight / num_vertices;

    // Correspondences for the current mesh, with IRLS weights at the current residuals.
    if (round > 0) surface.update(x);
    surface.closestAll(scan.points, closest);
    double distance_sum = 0.0;
    for (const SurfacePoint& point : closest) distance_sum += std::sqrt(point.squared_distance);
    report.mean_scan_to_model_distance = distance_sum / num_points;

    PlanePairs scan_pairs, model_pairs;
    double out[3];
    if (need_scan_to_model) {
      const Points face_normals = faceNormals(x, faces);
      for (int s = 0; s < num_points; ++s) {
        const int face = closest[s].face;
        const Eigen::Vector3d normal = face_normals.row(face).transpose();
        if (normal.dot(scan_normals.row(s).transpose()) < cos_threshold || normal.squaredNorm() == 0.0) continue;
        scan_pairs.index.push_back(s);
        scan_pairs.plane_point.push_back(scan.points.row(s).transpose());
        scan_pairs.plane_normal.push_back(normal);
        scan_pairs.corners.push_back(faces.row(face).transpose());
        scan_pairs.barycentric.push_back(closest[s].barycentric);
        const double r = normal.dot(closest[s].point - scan.points.row(s).transpose());
        scan_to_model_loss.evaluateSquared(r * r, out);
        scan_pairs.weight.push_back(scan_to_model_scale * out[1]);
      }
    }
    if (need_model_to_scan) {
      const Points normals = vertexNormals(x, faces);
      Eigen::VectorXi nearest;
      std::vector<SurfacePoint> on_scan;
      if (scan_surface) {
        scan_surface->closestAll(x, on_scan);
      } else {
        nearest = scan_tree->nearestIndices(x);
      }
      for (int i = 0; i < num_vertices; ++i) {
        const Eigen::Vector3d point =
            scan_surface ? on_scan[i].point : Eigen::Vector3d(scan.points.row(nearest[i]).transpose());
        const Eigen::Vector3d normal = scan_surface ? Eigen::Vector3d(scan_face_normals.row(on_scan[i].face).transpose())
                                                    : Eigen::Vector3d(scan_normals.row(nearest[i]).transpose());
        if (normals.row(i).dot(normal.transpose()) < cos_threshold || normals.row(i).squaredNorm() == 0.0 ||
            normal.squaredNorm() == 0.0) {
          continue;
        }
        if (max_support_squared > 0.0 && (x.row(i).transpose() - point).squaredNorm() > max_support_squared) continue;
        model_pairs.index.push_back(i);
        model_pairs.plane_point.push_back(point);
        model_pairs.plane_normal.push_back(normal);
        const double r = normal.dot(x.row(i).transpose() - point);
        model_to_scan_loss.evaluateSquared(r * r, out);
        model_pairs.weight.push_back(model_to_scan_scale * out[1]);
      }
    }
    report.scan_to_model_pairs = static_cast<int>(scan_pairs.index.size());
    report.model_to_scan_pairs = static_cast<int>(model_pairs.index.size());

    report.correspondence_seconds = secondsSince(round_begin);
    const Clock::time_point factorization_begin = Clock::now();

    // The round's system matrix: data + regularisers + proximal term.
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(9 * scan_pairs.index.size() + model_pairs.index.size());
    for (size_t k = 0; k < scan_pairs.index.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) {
          triplets.emplace_back(scan_pairs.corners[k][a], scan_pairs.corners[k][c],
                                scan_pairs.weight[k] * scan_pairs.barycentric[k][a] * scan_pairs.barycentric[k][c]);
        }
      }
    }
    for (size_t k = 0; k < model_pairs.index.size(); ++k) {
      triplets.emplace_back(model_pairs.index[k], model_pairs.index[k], model_pairs.weight[k]);
    }
    // Vertices in no data pair this round are held at their start (the fit) by the anchor.
    std::vector<int> unpaired;
    if (anchor_coefficient > 0.0) {
      std::vector<bool> paired(num_vertices, false);
      for (const auto& corners : scan_pairs.corners) {
        for (int a = 0; a < 3; ++a) paired[corners[a]] = true;
      }
      for (int i : model_pairs.index) paired[i] = true;
      for (int i = 0; i < num_vertices; ++i) {
        if (!paired[i]) {
          unpaired.push_back(i);
          triplets.emplace_back(i, i, anchor_coefficient);
        }
      }
    }
    SparseMatrix data_matrix(num_vertices, num_vertices);
    data_matrix.setFromTriplets(triplets.begin(), triplets.end());
    const SparseMatrix system = data_matrix + (2.0 * arap_coefficient + edge_coefficient) * graph.laplacian +
                                laplacian_coefficient * graph.umbrella_gram + proximal_coefficient * identity;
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
                  "raise proximal_weight (now " + number(options.proximal_weight) + ")");
    }

    report.factorization_seconds = secondsSince(factorization_begin);
    const Clock::time_point iterations_begin = Clock::now();
    const Points round_start = x;
    for (int iteration = 0; iteration < options.iterations_per_round; ++iteration) {
      // Local steps: plane projections, rotations, edge directions (all at the current x).
      b = proximal_coefficient * round_start + laplacian_coefficient * laplacian_rest;
      for (int i : unpaired) b.row(i) += anchor_coefficient * start.vertices.row(i);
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
      if (arap_coefficient > 0.0) {
        nonrigid::fitRotations(graph, x, rotations, threads);
        nonrigid::arapRightHandSide(graph, rotations, arap_b, threads);
        b += arap_coefficient * arap_b;
      }
      if (edge_coefficient > 0.0) {
        nonrigid::edgeRightHandSide(graph, x, edge_b, threads);
        b += edge_coefficient * edge_b;
      }
      // Global step.
      const Eigen::MatrixXd solution = cholesky.solve(Eigen::MatrixXd(b));
      if (!solution.allFinite()) {
        throw Error("non-rigid refinement: the solve of round " + std::to_string(round + 1) +
                    " gave non-finite positions; raise proximal_weight (now " + number(options.proximal_weight) + ")");
      }
      x = solution;
    }
    report.iteration_seconds = secondsSince(iterations_begin);

    // The energy reached, with this round's correspondences and the best rotations.
    report.data_cost = dataEnergy(scan_pairs, true, x, scan_to_model_loss, scan_to_model_scale) +
                       dataEnergy(model_pairs, false, x, model_to_scan_loss, model_to_scan_scale);
    double regularizer = 0.0;
    if (arap_coefficient > 0.0) {
      nonrigid::fitRotations(graph, x, rotations, threads);
      regularizer += arap_coefficient * nonrigid::arapEnergy(graph, x, rotations);
    }
    if (edge_coefficient > 0.0) regularizer += edge_coefficient * nonrigid::edgeEnergy(graph, x);
    if (laplacian_coefficient > 0.0) regularizer += laplacian_coefficient * nonrigid::laplacianEnergy(graph, x);
    report.regularizer_cost = regularizer;
    report.cost = report.data_cost + report.regularizer_cost;
    report.seconds = secondsSince(round_begin);
    result.rounds.push_back(report);
    if (progress) progress(stage, static_cast<double>(round + 1) / options.rounds);
  }

  surface.update(x);
  surface.closestAll(scan.points, closest);
  double distance_sum = 0.0;
  for (const SurfacePoint& point : closest) distance_sum += std::sqrt(point.squared_distance);
  result.final_mean_scan_to_model_distance = distance_sum / num_points;
  result.mesh.vertices = x;
  result.mesh.faces = faces;
  result.mesh.normals = vertexNormals(x, faces);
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
  for (int f = 0; f < scan_mesh.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int index = scan_mesh.faces(f, k);
      if (index < 0 || index >= scan_mesh.numVertices()) {
        throw Error(where + "scan mesh face " + std::to_string(f) + " has vertex index " + std::to_string(index) +
                    " outside [0, " + std::to_string(scan_mesh.numVertices()) + ")");
      }
    }
  }
  PointCloud scan;
  scan.points = scan_mesh.vertices;
  for (int i = 0; i < scan.numPoints(); ++i) {
    if (!scan.points.row(i).allFinite()) throw Error(where + "scan point " + std::to_string(i) + " is not finite");
  }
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
