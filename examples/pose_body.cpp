// Loads the default body model, sets a shape and a pose, and writes the posed body as a PLY.
//
//   pose_body [OUT.ply]        (default: posed_body.ply)
//
// The default model is the one the build made from the MakeHuman assets (or $HUMANFIT_MODEL).
#include <iostream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"

int main(int argc, char** argv) {
  const std::string output = argc > 1 ? argv[1] : "posed_body.ply";
  try {
    const humanfit::BodyModel model = humanfit::loadBodyModel(humanfit::defaultModelPath());

    humanfit::BodyParameters parameters = humanfit::BodyParameters::restPose(model);
    parameters.shape[0] = 1.5;  // one and a half standard deviations along the first component
    parameters.shape[1] = -1.0;

    // Axis-angle per joint, relative to the parent (radians). The body faces +Z and +Y is up,
    // so bending a knee backwards is a positive rotation about +X.
    auto setJoint = [&](const char* name, double x, double y, double z) {
      parameters.pose.segment<3>(3 * model.jointIndex(name)) = Eigen::Vector3d(x, y, z);
    };
    setJoint("thigh_l", -1.0, 0.0, 0.0);     // lift the left thigh forwards
    setJoint("calf_l", 1.2, 0.0, 0.0);       // bend the left knee
    setJoint("upperarm_r", 0.0, 0.0, -0.7);  // raise the right arm sideways
    setJoint("lowerarm_r", 0.0, 0.9, 0.0);   // bend the right elbow
    setJoint("neck_01", 0.2, 0.3, 0.0);      // nod and turn the head

    const humanfit::BodyState<double> state = humanfit::evaluateBody(model, parameters);
    humanfit::TriangleMesh mesh;
    mesh.vertices = state.vertices;
    mesh.faces = model.faces;
    humanfit::writeMesh(mesh, output);

    const int head = model.jointIndex("head");
    std::cout << "wrote " << output << ": " << mesh.numVertices() << " vertices, " << mesh.numFaces()
              << " faces; head joint at " << state.posed_joints.row(head) << " m\n";
  } catch (const std::exception& error) {
    std::cerr << "pose_body: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
