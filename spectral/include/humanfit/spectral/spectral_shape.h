#pragma once
// A triangle mesh that owns its expensive spectral quantities (geometry-central style):
// Laplacian, mass matrix, area and eigenbasis are computed on first request and cached.
// The shape keeps its own copy of the mesh, so the cache can never go stale.
//
// EigenbasisCache keeps eigenbases for many meshes, keyed on a fingerprint of the mesh's
// vertex and face arrays (and the operator choices), for callers that see the same mesh
// again (the pipeline's template, batch runs).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include "humanfit/core/mesh.h"
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

struct SpectralShapeOptions {
  LaplacianOptions laplacian;
  // Lumped Voronoi mass by default: diagonal, so pointwise products and projections stay cheap.
  MassType mass_type = MassType::Voronoi;
};

class SpectralShape {
 public:
  explicit SpectralShape(TriangleMesh mesh, const SpectralShapeOptions& options = {});

  const TriangleMesh& mesh() const { return mesh_; }
  int numVertices() const { return mesh_.numVertices(); }
  const SpectralShapeOptions& options() const { return options_; }

  const SparseMatrix& laplacian();  // #V by #V, PSD
  const SparseMatrix& mass();       // #V by #V
  const LaplacianSummary& laplacianSummary();
  double area();                    // sum of the mass matrix (area of the faces kept)

  // The first `count` eigenpairs. Computed once for the largest count asked so far; a
  // smaller count returns the leading columns of the cached basis (eigenpairs are sorted,
  // so they are the same pairs). eigen_options.count is ignored (count wins).
  Eigenbasis eigenbasis(int count, const EigenpairOptions& eigen_options = {});
  // How many times eigenpairs were actually computed (for tests of the cache).
  int eigenbasisComputations() const { return eigenbasis_computations_; }

 private:
  TriangleMesh mesh_;
  SpectralShapeOptions options_;
  std::optional<SparseMatrix> laplacian_;
  std::optional<SparseMatrix> mass_;
  LaplacianSummary laplacian_summary_;
  std::optional<Eigenbasis> eigenbasis_;
  int eigenbasis_computations_ = 0;
};

// The first `count` columns / values of a basis (count <= basis.size()).
Eigenbasis truncateEigenbasis(const Eigenbasis& basis, int count);

// 64-bit FNV-1a hash of the vertex coordinates' and face indices' bytes (and the sizes).
std::uint64_t meshFingerprint(const TriangleMesh& mesh);

class EigenbasisCache {
 public:
  // The first options.count eigenpairs of the mesh's Laplacian (mass type `mass_type`);
  // computed on a miss, or when more pairs are asked than are cached.
  Eigenbasis eigenbasis(const TriangleMesh& mesh, const EigenpairOptions& options = {},
                        const SpectralShapeOptions& shape_options = {});
  int computations() const { return computations_; }
  void clear() { entries_.clear(); }

 private:
  std::map<std::tuple<std::uint64_t, int, double, bool>, Eigenbasis> entries_;
  int computations_ = 0;
};

}  // namespace humanfit
