#pragma once
// The default model as the tests load it, and a body of it as a mesh evaluated the way the
// fitter evaluates it (no pose blend shapes).

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"

namespace humanfit::testing {

inline const BodyModel& defaultModel() {
  static const BodyModel loaded = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return loaded;
}

inline TriangleMesh defaultModelMesh(const BodyParameters& body) {
  ForwardOptions no_blend_shapes;
  no_blend_shapes.use_pose_blend_shapes = false;
  TriangleMesh mesh;
  mesh.vertices = evaluateBody(defaultModel(), body, no_blend_shapes).vertices;
  mesh.faces = defaultModel().faces;
  return mesh;
}

}  // namespace humanfit::testing
