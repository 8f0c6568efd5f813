#pragma once
// A scan of a default-model body as preprocessing gives it (for tests of the registration
// stages that take a preprocessed scan).

#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_body.h"

namespace humanfit::testing {

// A remeshed surface of 6,000 vertices with its vertex normals, 1 mm noise.
inline TriangleMesh remeshedScanWithNormals(const BodyParameters& body) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 6000;
  options.noise_mm = 1.0;
  TriangleMesh mesh = virtualScanOfBody(defaultModel(), body, options).mesh();
  mesh.normals = vertexNormals(mesh.vertices, mesh.faces);
  return mesh;
}

}  // namespace humanfit::testing
