#include "humanfit/registration/registration_outputs.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/registration/registration_preview.h"
#include "humanfit/render/color_map.h"
#include "humanfit/core/json_file.h"

namespace humanfit {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kRedDistanceMetres = 0.01;
constexpr const char* kPreviewFile = "preview.png";

json statisticsJson(const DistanceStatistics& statistics) {
  return {{"unit", "scan units"},        {"points", statistics.count}, {"mean", statistics.mean},
          {"median", statistics.median}, {"p95", statistics.p95},      {"max", statistics.max}};
}

json selfCheckJson(const SelfCheck& check) {
  const SelfCheckMeasures& m = check.measures;
  json penetrations = json::array();
  for (const PenetratingParts& pair : m.penetrations) {
    penetrations.push_back(
        {{"part", pair.part}, {"through", pair.through}, {"vertices", pair.vertices}, {"deepest_m", pair.deepest}});
  }
  json unsupported_parts = json::array();
  for (const UnsupportedPart& part : m.unsupported_parts) {
    unsupported_parts.push_back({{"part", part.part}, {"fraction", part.fraction}});
  }
  return {{"status", registrationStatusName(check.status)},
          {"reasons", check.reasons},
          {"scan_to_result_m", {{"mean", m.scan_to_result_mean}, {"p95", m.scan_to_result_p95}}},
          {"unexplained_scan_fraction", m.unexplained_scan_fraction},
          {"deep_unexplained_scan_fraction", m.deep_unexplained_scan_fraction},
          {"result_to_scan_m", {{"mean", m.result_to_scan_mean}, {"p95", m.result_to_scan_p95}}},
          {"unsupported_result_fraction", m.unsupported_result_fraction},
          {"unsupported_parts", unsupported_parts},
          {"penetrations", penetrations},
          {"joints_at_limits", m.joints_at_limits},
          {"prior_distance", m.prior_distance},
          {"shape_distance", m.shape_distance}};
}

json reportJson(const RegistrationTemplate& model_template, const std::string& scan_path,
                const RegistrationResult& result, const json& preview) {
  json report;
  report["status"] = registrationStatusName(result.check.status);
  report["self_check"] = selfCheckJson(result.check);
  report["scan"] = scan_path;
  report["model_vertices"] = model_template.model().numVertices();
  report["scale"] = result.scan.scale;
  report["preprocess"] = result.scan.summary.oneLine();
  report["seconds"] = result.seconds;
  report["stages"] = json::array();
  for (const StageTiming& stage : result.stages) {
    report["stages"].push_back({{"name", stage.name}, {"seconds", stage.seconds}, {"detail", stage.detail}});
  }
  if (result.spectral) {
    const SymmetryReport& symmetry = result.spectral->symmetry;
    json regions = json::array();
    for (const RegionOrientation& region : symmetry.regions) {
      regions.push_back({{"name", region.name},
                         {"triples", region.triples},
                         {"score_before", region.score_before},
                         {"score_after", region.score_after},
                         {"action", region.action}});
    }
    report["symmetry"] = {{"whole_body_before", symmetry.whole_body_before},
                          {"whole_body_after", symmetry.whole_body_after},
                          {"mirrored_whole_body", symmetry.mirrored_whole_body},
                          {"labelling_scores", result.spectral->labelling_scores},
                          {"labelling_energies", result.spectral->labelling_energies},
                          {"fixes", symmetry.fixes},
                          {"regions", regions}};
  }
  json fit_stages = json::array();
  for (const FitStageReport& stage : result.fit.stages) {
    fit_stages.push_back({{"name", stage.name},
                          {"initial_cost", stage.initial_cost},
                          {"final_cost", stage.final_cost},
                          {"iterations", stage.iterations},
                          {"seconds", stage.seconds},
                          {"detail", stage.detail}});
  }
  report["chamfer_fit_stages"] = fit_stages;
  report["chosen_start"] = result.chosen_start;
  report["score"] = result.score;
  json hypotheses = json::array();
  for (const StartHypothesis& hypothesis : result.hypotheses) {
    hypotheses.push_back({{"name", hypothesis.name}, {"coarse_score", hypothesis.score}});
  }
  report["hypotheses"] = hypotheses;
  if (result.refinement) {
    json rounds = json::array();
    for (const NonrigidRoundReport& round : result.refinement->rounds) {
      rounds.push_back({{"cost", round.cost},
                        {"mean_scan_to_model_distance_m", round.mean_scan_to_model_distance},
                        {"seconds", round.seconds}});
    }
    report["refinement_rounds"] = rounds;
  }
  report["partial"] = {{"partial", result.partial.partial},
                       {"reason", result.partial.reason},
                       {"normal_mean", result.partial.normal_mean}};
  // Over the points preprocessing kept; the distances of every input point are named so.
  report["errors"] = {{"scan_to_fitted", statisticsJson(result.fitted_distances)},
                      {"scan_to_registered", statisticsJson(result.registered_distances)},
                      {"set_aside_points", result.set_aside_points},
                      {"all_input_points_to_registered", statisticsJson(result.registered_distances_all_input)}};
  report["preview"] = preview;
  report["outputs"] = registrationOutputFiles();
  return report;
}

void writeCorrespondences(const std::string& path, const TriangleMesh& registered, const Points& scan_points,
                          Eigen::VectorXd& distances) {
  const MeshClosestPoint closest(registered);
  std::vector<SurfacePoint> hits;
  closest.closestAll(scan_points, hits);
  distances.resize(scan_points.rows());
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# humanfit correspondences: one line per scan vertex, in the scan's order\n"
           "# vertex face b0 b1 b2 distance   (face of registered.ply, barycentric weights of its corners, "
           "distance in scan units)\n";
    out << std::setprecision(9);
    for (Eigen::Index i = 0; i < scan_points.rows(); ++i) {
      const SurfacePoint& hit = hits[static_cast<std::size_t>(i)];
      distances[i] = std::sqrt(hit.squared_distance);
      out << i << ' ' << hit.face << ' ' << hit.barycentric[0] << ' ' << hit.barycentric[1] << ' ' << hit.barycentric[2]
          << ' ' << distances[i] << '\n';
    }
  });
}

// report.json's "preview": the file and its cost, or why there is none.
json previewJson(const RegistrationOutputOptions& options, const RegistrationPreviewOutcome& outcome) {
  if (!options.preview) return {{"file", nullptr}, {"reason", "turned off"}};
  if (!outcome.written) return {{"file", nullptr}, {"error", outcome.error}};
  return {{"file", kPreviewFile},
          {"width", outcome.file.width},
          {"height", outcome.file.height},
          {"bytes", outcome.file.bytes},
          {"seconds", outcome.file.seconds}};
}

}  // namespace

const std::vector<std::string>& registrationOutputFiles() {
  static const std::vector<std::string> files = {"registered.ply",      "fitted.ply", "params.json",
                                                 "correspondences.txt", "error.ply",  "report.json"};
  return files;
}

void validateRegistrationOutputOptions(const RegistrationOutputOptions& options) {
  if (options.preview) validatePreviewOptions(options.preview_options);
}

RegistrationPreviewOutcome writeRegistrationOutputs(const std::string& directory,
                                                    const RegistrationTemplate& model_template,
                                                    const TriangleMesh& scan, const std::string& scan_path,
                                                    const RegistrationResult& result,
                                                    const RegistrationOutputOptions& options) {
  validateRegistrationOutputOptions(options);
  const fs::path folder(directory);
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw Error("cannot create the output folder '" + directory + "': " + error.message());
  fs::remove(folder / "report.json", error);  // the folder is incomplete until the new report lands
  fs::remove(folder / kPreviewFile, error);   // an older run's picture, whether or not this run draws one

  writeMesh(result.registered, (folder / "registered.ply").string());
  writeMesh(result.fitted, (folder / "fitted.ply").string());
  writeJsonFile((folder / "params.json").string(), bodyParametersToJson(model_template.model(), result.parameters));
  Eigen::VectorXd distances;
  writeCorrespondences((folder / "correspondences.txt").string(), result.registered, scan.vertices, distances);
  const Colors colors = distanceColors(distances, kRedDistanceMetres / result.scan.scale);
  if (scan.numFaces() > 0) {
    TriangleMesh coloured;
    coloured.vertices = scan.vertices;
    coloured.faces = scan.faces;
    coloured.colors = colors;
    writeMesh(coloured, (folder / "error.ply").string());
  } else {
    PointCloud coloured;
    coloured.points = scan.vertices;
    coloured.colors = colors;
    coloured.scalars["distance"] = distances;
    writePointCloud(coloured, (folder / "error.ply").string());
  }
  RegistrationPreviewOutcome preview;
  if (options.preview) {
    try {
      preview.file =
          writeRegistrationPreview((folder / kPreviewFile).string(), result, scan_path, options.preview_options);
      preview.written = true;
    } catch (const Error& failure) {
      preview.error = failure.what();
    }
  }
  writeJsonFile((folder / "report.json").string(),
                reportJson(model_template, scan_path, result, previewJson(options, preview)));
  return preview;
}

bool registrationOutputsComplete(const std::string& directory) {
  const fs::path folder(directory);
  std::ifstream file(folder / "report.json");
  if (!file) return false;
  const json report = json::parse(file, nullptr, false);
  if (report.is_discarded() || !report.is_object()) return false;
  const auto status = report.find("status");
  if (status == report.end() || !status->is_string()) return false;
  if (*status != "ok" && *status != "suspect" && *status != "failed") return false;
  for (const std::string& name : registrationOutputFiles()) {
    if (!fs::exists(folder / name)) return false;
  }
  return true;
}

namespace {

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

BatchFields registrationFields(const RegistrationResult& result) {
  std::string reasons;
  for (const std::string& reason : result.check.reasons) reasons += (reasons.empty() ? "" : "; ") + reason;
  return {{"check", registrationStatusName(result.check.status)},
          {"check_reasons", reasons},
          {"mean_distance", number(result.registered_distances.mean)},
          {"p95_distance", number(result.registered_distances.p95)},
          {"set_aside_points", std::to_string(result.set_aside_points)},
          {"partial", result.partial.partial ? "yes" : "no"}};
}

BatchRecord registrationRecord(const std::string& directory) {
  const fs::path path = fs::path(directory) / "report.json";
  std::ifstream file(path);
  if (!file) throw Error("cannot read '" + path.string() + "'");
  const json report = json::parse(file, nullptr, false);
  if (report.is_discarded() || !report.is_object()) throw Error("'" + path.string() + "' is not a JSON object");
  std::string reasons;
  if (report.contains("self_check") && report["self_check"].contains("reasons")) {
    for (const json& reason : report["self_check"]["reasons"]) {
      reasons += (reasons.empty() ? "" : "; ") + reason.get<std::string>();
    }
  }
  BatchFields fields = {{"check", report.value("status", "")}, {"check_reasons", reasons}};
  if (report.contains("errors") && report["errors"].contains("scan_to_registered")) {
    const json& errors = report["errors"]["scan_to_registered"];
    fields.push_back({"mean_distance", number(errors.value("mean", 0.0))});
    fields.push_back({"p95_distance", number(errors.value("p95", 0.0))});
    if (report["errors"].contains("set_aside_points")) {
      fields.push_back({"set_aside_points", std::to_string(report["errors"].value("set_aside_points", 0))});
    }
  }
  if (report.contains("partial") && report["partial"].is_object()) {
    fields.push_back({"partial", report["partial"].value("partial", false) ? "yes" : "no"});
  }
  const auto seconds = report.find("seconds");
  return {seconds != report.end() && seconds->is_number() ? seconds->get<double>() : 0.0, fields};
}

}  // namespace humanfit
