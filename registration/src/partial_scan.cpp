#include "humanfit/registration/partial_scan.h"

#include <Eigen/Geometry>

#include "humanfit/core/error.h"
#include "number_text.h"

namespace humanfit {

PartialMode parsePartialMode(const std::string& name) {
  if (name == "auto") return PartialMode::Auto;
  if (name == "partial") return PartialMode::Partial;
  if (name == "whole") return PartialMode::Whole;
  throw Error("unknown partial mode '" + name + "'; expected 'auto', 'partial' or 'whole'");
}

std::string partialModeName(PartialMode mode) {
  switch (mode) {
    case PartialMode::Auto:
      return "auto";
    case PartialMode::Partial:
      return "partial";
    case PartialMode::Whole:
      return "whole";
  }
  throw Error("unknown partial mode " + std::to_string(static_cast<int>(mode)));
}

double normalMeanLength(const TriangleMesh& scan) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  if (scan.numFaces() > 0) {
    for (Eigen::Index f = 0; f < scan.faces.rows(); ++f) {
      const Eigen::Vector3d a = scan.vertices.row(scan.faces(f, 0));
      const Eigen::Vector3d b = scan.vertices.row(scan.faces(f, 1));
      const Eigen::Vector3d c = scan.vertices.row(scan.faces(f, 2));
      Eigen::Vector3d area_normal = 0.5 * (b - a).cross(c - a);
      // Wound either way: turned to agree with the corners' outward normals.
      const Eigen::Vector3d corners =
          scan.normals.row(scan.faces(f, 0)) + scan.normals.row(scan.faces(f, 1)) + scan.normals.row(scan.faces(f, 2));
      if (scan.normals.rows() == scan.numVertices() && area_normal.dot(corners) < 0.0) area_normal = -area_normal;
      sum += area_normal;
      weight += area_normal.norm();
    }
  } else {
    if (scan.normals.rows() != scan.numVertices()) throw Error("partial-scan detection: the scan has no normals");
    sum = scan.normals.colwise().sum().transpose();
    weight = static_cast<double>(scan.normals.rows());
  }
  return weight > 0.0 ? sum.norm() / weight : 0.0;
}

PartialScan partialBeforeFit(const PreparedScan& scan, PartialMode mode, const PartialDetectionOptions& options) {
  validatePartialDetectionOptions(options);
  PartialScan result;
  result.normal_mean = normalMeanLength(scan.mesh);
  const std::string figure = "mean normal " + fixed(result.normal_mean, 2);
  if (mode == PartialMode::Partial) {
    result.partial = true;
    result.reason = "given as partial (" + figure + ")";
  } else if (mode == PartialMode::Whole) {
    result.reason = "given as whole (" + figure + ")";
  } else if (result.normal_mean > options.one_sided_normals) {
    result.partial = true;
    result.reason = "one-sided: its normals' " + figure + " is over " + fixed(options.one_sided_normals, 2) +
                    " (0 for a whole surface), as for a single view";
  } else {
    result.reason = "whole: " + figure + " (at most " + fixed(options.one_sided_normals, 2) + ")";
  }
  return result;
}

PartialScan partialAfterFit(const SelfCheck& check, const SelfCheckOptions& options, double normal_mean) {
  validateSelfCheckOptions(options);
  PartialScan result;
  result.normal_mean = normal_mean;
  const SelfCheckMeasures& m = check.measures;
  if (m.unexplained_scan_fraction <= options.suspect_unexplained_scan &&
      m.unsupported_result_fraction > options.suspect_unsupported_result) {
    result.partial = true;
    result.reason = "covers part of a body: the fitted body explains the scan (" +
                    percent(m.unexplained_scan_fraction) + " of it farther than " +
                    fixed(1000 * options.far_distance, 0) + " mm) but " + percent(m.unsupported_result_fraction) +
                    " of the body has no scan that near";
  }
  return result;
}

}  // namespace humanfit
