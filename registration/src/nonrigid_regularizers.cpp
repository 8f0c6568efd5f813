// ARAP, edge-length and displacement-Laplacian terms in local/global form
// (see nonrigid_regularizers.h).
#include "nonrigid_regularizers.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <functional>

#include "humanfit/core/parallel_for.h"

namespace humanfit::nonrigid {

MeshGraph buildMeshGraph(const TriangleMesh& mesh) {
  MeshGraph graph;
  graph.num_vertices = mesh.numVertices();
  graph.rest = mesh.vertices;
  graph.neighbors.assign(graph.num_vertices, {});
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces(f, k), b = mesh.faces(f, (k + 1) % 3);
      if (a == b) continue;
      graph.neighbors[a].push_back(b);
      graph.neighbors[b].push_back(a);
    }
  }
  std::vector<Eigen::Triplet<double>> laplacian, umbrella;
  graph.neighbor_rest_lengths.resize(graph.num_vertices);
  for (int i = 0; i < graph.num_vertices; ++i) {
    std::vector<int>& ring = graph.neighbors[i];
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    const Eigen::RowVector3d p = graph.rest.row(i);
    for (const int j : ring) {
      const double length = (p - graph.rest.row(j)).norm();
      graph.neighbor_rest_lengths[i].push_back(length);
      if (i < j) {
        graph.edges.push_back({i, j});
        graph.rest_lengths.push_back(length);
      }
      laplacian.emplace_back(i, j, -1.0);
    }
    laplacian.emplace_back(i, i, static_cast<double>(ring.size()));
    umbrella.emplace_back(i, i, 1.0);
    if (!ring.empty()) {
      const double share = 1.0 / static_cast<double>(ring.size());
      for (const int j : ring) umbrella.emplace_back(i, j, -share);
    }
  }
  graph.laplacian.resize(graph.num_vertices, graph.num_vertices);
  graph.laplacian.setFromTriplets(laplacian.begin(), laplacian.end());
  SparseMatrix u(graph.num_vertices, graph.num_vertices);
  u.setFromTriplets(umbrella.begin(), umbrella.end());
  graph.umbrella_gram = SparseMatrix(u.transpose()) * u;
  return graph;
}

void runParallel(int num_threads, int count, const std::function<void(int, int)>& body) {
  parallelFor(count, 256, body, num_threads);
}

void fitRotations(const MeshGraph& graph, const Points& x, std::vector<Eigen::Matrix3d>& rotations, int num_threads) {
  rotations.resize(graph.num_vertices);
  runParallel(num_threads, graph.num_vertices, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      const Eigen::Vector3d p = graph.rest.row(i).transpose(), xi = x.row(i).transpose();
      for (const int j : graph.neighbors[i]) {
        covariance += (p - graph.rest.row(j).transpose()) * (xi - x.row(j).transpose()).transpose();
      }
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d u = svd.matrixU();
      Eigen::Matrix3d rotation = svd.matrixV() * u.transpose();
      if (rotation.determinant() < 0.0) {
        u.col(2) *= -1.0;  // the smallest singular value's direction (Eigen sorts them descending)
        rotation = svd.matrixV() * u.transpose();
      }
      rotations[i] = rotation;
    }
  });
}

void arapRightHandSide(const MeshGraph& graph, const std::vector<Eigen::Matrix3d>& rotations, Points& b,
                       int num_threads) {
  b.resize(graph.num_vertices, 3);
  runParallel(num_threads, graph.num_vertices, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const Eigen::Vector3d p = graph.rest.row(i).transpose();
      for (const int j : graph.neighbors[i]) sum += (rotations[i] + rotations[j]) * (p - graph.rest.row(j).transpose());
      b.row(i) = sum.transpose();
    }
  });
}

void edgeRightHandSide(const MeshGraph& graph, const Points& x, Points& b, int num_threads) {
  b.resize(graph.num_vertices, 3);
  runParallel(num_threads, graph.num_vertices, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
      const std::vector<int>& ring = graph.neighbors[i];
      for (size_t k = 0; k < ring.size(); ++k) {
        const int j = ring[k];
        Eigen::RowVector3d direction = x.row(i) - x.row(j);
        double length = direction.norm();
        if (!(length > 0.0)) {
          direction = graph.rest.row(i) - graph.rest.row(j);
          length = direction.norm();
        }
        if (length > 0.0) sum += (graph.neighbor_rest_lengths[i][k] / length) * direction;
      }
      b.row(i) = sum;
    }
  });
}

double arapEnergy(const MeshGraph& graph, const Points& x, const std::vector<Eigen::Matrix3d>& rotations) {
  double energy = 0.0;
  for (int i = 0; i < graph.num_vertices; ++i) {
    const Eigen::Vector3d p = graph.rest.row(i).transpose(), xi = x.row(i).transpose();
    for (const int j : graph.neighbors[i]) {
      energy += ((xi - x.row(j).transpose()) - rotations[i] * (p - graph.rest.row(j).transpose())).squaredNorm();
    }
  }
  return energy;
}

double edgeEnergy(const MeshGraph& graph, const Points& x) {
  double energy = 0.0;
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    const double length = (x.row(graph.edges[e][0]) - x.row(graph.edges[e][1])).norm();
    energy += (length - graph.rest_lengths[e]) * (length - graph.rest_lengths[e]);
  }
  return energy;
}

double laplacianEnergy(const MeshGraph& graph, const Points& x) {
  const Eigen::MatrixXd d = x - graph.rest;
  // sum_i ||(U d)_i||^2 = trace(d^T U^T U d)
  return (d.transpose() * (graph.umbrella_gram * d)).trace();
}

}  // namespace humanfit::nonrigid
