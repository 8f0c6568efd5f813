#include "humanfit/registration/registration_preview.h"

#include <filesystem>

#include "humanfit/bodymodel/rotation.h"

namespace humanfit {

PreviewFile writeRegistrationPreview(const std::string& path, const RegistrationResult& result,
                                     const std::string& scan_name, const PreviewOptions& options) {
  TriangleMesh registered = result.registered;
  registered.vertices *= result.scan.scale;
  std::vector<Eigen::Vector3d> landmarks;
  if (result.scan_extremities) {
    const Extremities& found = result.scan_extremities->extremities;
    for (int vertex : {found.head, found.hands[0], found.hands[1], found.feet[0], found.feet[1]}) {
      if (vertex >= 0 && vertex < result.scan.working.numVertices()) {
        landmarks.push_back(result.scan.working.vertices.row(vertex).transpose());
      }
    }
  }
  std::string reasons;
  for (const std::string& reason : result.check.reasons) reasons += (reasons.empty() ? "" : "; ") + reason;
  const double to_metres = result.scan.scale;
  const std::string title = previewTitle(
      registrationStatusName(result.check.status), to_metres * result.registered_distances.mean,
      to_metres * result.registered_distances.p95, std::filesystem::path(scan_name).filename().string(), reasons);
  return writeFittedBodyPreview(path, result.scan.mesh, registered, axisAngleToRotation(result.parameters.pose.data()),
                                landmarks, title, options);
}

}  // namespace humanfit
