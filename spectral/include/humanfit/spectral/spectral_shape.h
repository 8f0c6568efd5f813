#pragma once
// A triangle mesh or a point cloud that owns its expensive spectral quantities
// (geometry-central style): Laplacian, mass matrix, area and eigenbasis are computed on
// first request and cached. The shape keeps its own copy of the mesh, so the cache can
// never go stale. A shape made by fromPointCloud has a mesh() without faces and uses the
// point-cloud Laplacian (point_cloud_laplacian.h); everything else works the same, so
// matchShapes can map a template mesh to a scan given as points.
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
#include "humanfit/spectral/point_cloud_laplacian.h"

namespace humanfit {

struct SpectralShapeOptions {
  LaplacianOptions laplacian;
  // Lumped Voronoi mass by default: diagonal, so pointwise products and projections stay cheap.
  MassType mass_type = MassType::Voronoi;
};

// Checks the Laplacian options (validateLaplacianOptions); throws humanfit::Error naming
// the field. The SpectralShape constructor calls it.
void validateSpectralShapeOptions(const SpectralShapeOptions& options);

class SpectralShape {
 public:
  explicit SpectralShape(TriangleMesh mesh, const SpectralShapeOptions& options = {});
  // A shape on a point cloud: mesh() has the cloud's points as vertices (and its normals),
  // no faces; laplacian() and mass() are pointCloudLaplacian's L and lumped M (computed on
  // first request; options().mass_type and options().laplacian are not used). Throws as
  // pointCloudLaplacian when they are first computed.
  static SpectralShape fromPointCloud(const PointCloud& cloud, const PointCloudLaplacianOptions& options = {});

  const TriangleMesh& mesh() const { return mesh_; }
  bool isPointCloud() const { return point_cloud_options_.has_value(); }
  int numVertices() const { return mesh_.numVertices(); }
  const SpectralShapeOptions& options() const { return options_; }

  const SparseMatrix& laplacian();             // #V by #V, PSD
  const SparseMatrix& mass();                  // #V by #V
  const LaplacianSummary& laplacianSummary();  // (all zero for a point cloud)
  // For a point cloud: the local triangles and their summary; throws for a mesh.
  const PointCloudOperators& pointCloudOperators();
  double area();  // sum of the mass matrix (area of the faces kept)

  // The first `count` eigenpairs. Computed once for the largest count asked so far; a
  // smaller count returns the leading columns of the cached basis (eigenpairs are sorted,
  // so they are the same pairs). eigen_options.count is ignored (count wins).
  Eigenbasis eigenbasis(int count, const EigenpairOptions& eigen_options = {});
  // How many times eigenpairs were actually computed (for tests of the cache).
  int eigenbasisComputations() const { return eigenbasis_computations_; }

 private:
  void computePointCloudOperators();

  TriangleMesh mesh_;
  SpectralShapeOptions options_;
  std::optional<PointCloudLaplacianOptions> point_cloud_options_;
  std::optional<PointCloudOperators> point_cloud_operators_;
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
