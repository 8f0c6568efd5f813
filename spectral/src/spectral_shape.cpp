#include "humanfit/spectral/spectral_shape.h"

#include <cstring>
#include <utility>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

void hashBytes(std::uint64_t& hash, const void* data, std::size_t size) {
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
}

}  // namespace

SpectralShape::SpectralShape(TriangleMesh mesh, const SpectralShapeOptions& options)
    : mesh_(std::move(mesh)), options_(options) {
  validateSpectralShapeOptions(options_);
}

SpectralShape SpectralShape::fromPointCloud(const PointCloud& cloud, const PointCloudLaplacianOptions& options) {
  TriangleMesh mesh;
  mesh.vertices = cloud.points;
  mesh.faces.resize(0, 3);
  mesh.normals = cloud.normals;
  mesh.colors = cloud.colors;
  SpectralShape shape(std::move(mesh));
  shape.point_cloud_options_ = options;
  return shape;
}

void SpectralShape::computePointCloudOperators() {
  if (point_cloud_operators_) return;
  PointCloud cloud;
  cloud.points = mesh_.vertices;
  cloud.normals = mesh_.normals;
  point_cloud_operators_ = pointCloudLaplacian(cloud, *point_cloud_options_);
  laplacian_summary_ = LaplacianSummary{};
  laplacian_summary_.negative_weight_edges = point_cloud_operators_->summary.negative_weight_edges;
}

const PointCloudOperators& SpectralShape::pointCloudOperators() {
  if (!isPointCloud()) throw Error("SpectralShape::pointCloudOperators: this shape is a mesh, not a point cloud");
  computePointCloudOperators();
  return *point_cloud_operators_;
}

const SparseMatrix& SpectralShape::laplacian() {
  if (isPointCloud()) {
    computePointCloudOperators();
    return point_cloud_operators_->laplacian;
  }
  if (!laplacian_) laplacian_ = cotangentLaplacian(mesh_, options_.laplacian, &laplacian_summary_);
  return *laplacian_;
}

const LaplacianSummary& SpectralShape::laplacianSummary() {
  laplacian();
  return laplacian_summary_;
}

const SparseMatrix& SpectralShape::mass() {
  if (isPointCloud()) {
    computePointCloudOperators();
    return point_cloud_operators_->mass;
  }
  if (!mass_) mass_ = massMatrix(mesh_, options_.mass_type, options_.laplacian);
  return *mass_;
}

double SpectralShape::area() { return mass().sum(); }

Eigenbasis SpectralShape::eigenbasis(int count, const EigenpairOptions& eigen_options) {
  if (!eigenbasis_ || eigenbasis_->size() < count) {
    EigenpairOptions options = eigen_options;
    options.count = count;
    eigenbasis_ = laplacianEigenpairs(laplacian(), mass(), options);
    ++eigenbasis_computations_;
  }
  return truncateEigenbasis(*eigenbasis_, count);
}

Eigenbasis truncateEigenbasis(const Eigenbasis& basis, int count) {
  if (count < 0 || count > basis.size()) {
    throw Error("truncateEigenbasis: asked for " + std::to_string(count) + " of " + std::to_string(basis.size()) +
                " eigenpairs");
  }
  if (count == basis.size()) return basis;
  Eigenbasis result;
  result.eigenvalues = basis.eigenvalues.head(count);
  result.eigenvectors = basis.eigenvectors.leftCols(count);
  result.summary = basis.summary;
  result.summary.count = count;
  return result;
}

std::uint64_t meshFingerprint(const TriangleMesh& mesh) {
  std::uint64_t hash = 14695981039346656037ull;
  const std::int64_t sizes[2] = {mesh.vertices.rows(), mesh.faces.rows()};
  hashBytes(hash, sizes, sizeof sizes);
  hashBytes(hash, mesh.vertices.data(), sizeof(double) * mesh.vertices.size());
  hashBytes(hash, mesh.faces.data(), sizeof(int) * mesh.faces.size());
  return hash;
}

Eigenbasis EigenbasisCache::eigenbasis(const TriangleMesh& mesh, const EigenpairOptions& options,
                                       const SpectralShapeOptions& shape_options) {
  const auto key =
      std::make_tuple(meshFingerprint(mesh), static_cast<int>(shape_options.mass_type),
                      shape_options.laplacian.minimum_face_quality, shape_options.laplacian.clamp_negative_weights);
  auto found = entries_.find(key);
  if (found != entries_.end() && found->second.size() >= options.count) {
    return truncateEigenbasis(found->second, options.count);
  }
  const SparseMatrix laplacian = cotangentLaplacian(mesh, shape_options.laplacian);
  const SparseMatrix mass = massMatrix(mesh, shape_options.mass_type, shape_options.laplacian);
  Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
  ++computations_;
  entries_[key] = basis;
  return basis;
}

}  // namespace humanfit
