#include "humanfit/registration/spectral_initialisation.h"

#include <chrono>
#include <iomanip>
#include <limits>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/orientation_operator.h"

namespace humanfit {
namespace {

void requireLandmarks(const ExtremityVertices& landmarks, int num_vertices, const std::string& which) {
  for (int l = 0; l < 5; ++l) {
    if (landmarks[l] < 0 || landmarks[l] >= num_vertices) {
      throw Error("spectralCorrespondences: " + which + " landmark " + std::to_string(l) + " is vertex " +
                  std::to_string(landmarks[l]) + "; the shape has " + std::to_string(num_vertices) + " vertices");
    }
  }
}

// The scan's descriptor blocks (WKS, then one block per landmark in scan_landmarks order)
// reordered so landmark block l corresponds to the template's landmark l.
Eigen::MatrixXd permutedBlocks(const Eigen::MatrixXd& descriptors, const std::array<int, 5>& order) {
  const Eigen::Index width = descriptors.cols() / 6;
  Eigen::MatrixXd result(descriptors.rows(), descriptors.cols());
  result.leftCols(width) = descriptors.leftCols(width);
  for (int l = 0; l < 5; ++l)
    result.middleCols(width * (1 + l), width) = descriptors.middleCols(width * (1 + order[l]), width);
  return result;
}

// The same reordering of one operator per descriptor column.
std::vector<Eigen::MatrixXd> permutedBlocks(const std::vector<Eigen::MatrixXd>& operators,
                                            const std::array<int, 5>& order) {
  const std::size_t width = operators.size() / 6;
  std::vector<Eigen::MatrixXd> result(operators.begin(), operators.begin() + width);
  for (int l = 0; l < 5; ++l) {
    const auto block = operators.begin() + width * (1 + order[l]);
    result.insert(result.end(), block, block + width);
  }
  return result;
}

}  // namespace

std::string SpectralCorrespondences::oneLine() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "labelling scores";
  for (double score : labelling_scores) out << " " << score;
  out << std::setprecision(4) << " (energies";
  for (double energy : labelling_energies) out << " " << energy;
  out << ")" << std::setprecision(2);
  out << "; " << zoomout.oneLine() << "; " << symmetry.oneLine() << "; " << std::setprecision(1) << seconds << " s";
  return out.str();
}

SpectralCorrespondences spectralCorrespondences(const OrientationTriples& triples, SpectralShape& template_shape,
                                                SpectralShape& scan_shape, const Points& scan_normals,
                                                const ExtremityVertices& template_landmarks,
                                                const ExtremityVertices& scan_landmarks,
                                                const SpectralInitialisationOptions& options,
                                                const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  requireLandmarks(template_landmarks, template_shape.numVertices(), "template");
  requireLandmarks(scan_landmarks, scan_shape.numVertices(), "scan");
  if (template_shape.numVertices() != triples.vertex_regions.size()) {
    throw Error("spectralCorrespondences: the template shape has " + std::to_string(template_shape.numVertices()) +
                " vertices, the orientation triples were made for " + std::to_string(triples.vertex_regions.size()));
  }
  if (scan_normals.rows() != scan_shape.numVertices()) {
    throw Error("spectralCorrespondences: " + std::to_string(scan_normals.rows()) + " normals for a scan shape of " +
                std::to_string(scan_shape.numVertices()) + " vertices");
  }
  const MatchOptions& match = options.match;
  const int basis_size = std::max(match.final_size, match.descriptor_basis_size);
  if (progress) progress("spectral: template eigenpairs", -1);
  const Eigenbasis template_basis = template_shape.eigenbasis(basis_size, match.eigenpairs);
  if (progress) progress("spectral: scan eigenpairs", -1);
  const Eigenbasis scan_basis = scan_shape.eigenbasis(basis_size, match.eigenpairs);

  if (progress) progress("spectral: descriptors", -1);
  const std::vector<int> template_ids(template_landmarks.begin(), template_landmarks.end());
  const std::vector<int> scan_ids(scan_landmarks.begin(), scan_landmarks.end());
  const Eigen::MatrixXd template_descriptors =
      matchingDescriptors(truncateEigenbasis(template_basis, match.descriptor_basis_size), template_ids, match);
  const Eigen::MatrixXd scan_descriptors =
      matchingDescriptors(truncateEigenbasis(scan_basis, match.descriptor_basis_size), scan_ids, match);

  const Eigenbasis template_small = truncateEigenbasis(template_basis, match.initial_size);
  const Eigenbasis scan_small = truncateEigenbasis(scan_basis, match.initial_size);
  // The template's operators pair with the scan's, which are reordered per labelling.
  OrientationOperatorPairs orientation;
  std::vector<Eigen::MatrixXd> scan_orientation;
  if (match.functional_map.orientation_weight > 0) {
    if (progress) progress("spectral: orientation operators", -1);
    orientation.source = orientationOperators(triangleGradients(template_shape, outwardNormals(template_shape)),
                                              template_small.eigenvectors, template_shape.mass(), template_descriptors);
    scan_orientation = orientationOperators(triangleGradients(scan_shape, scan_normals), scan_small.eigenvectors,
                                            scan_shape.mass(), scan_descriptors);
  }

  // The four labellings of the scan's hands (slots 1, 2) and feet (slots 3, 4).
  SpectralCorrespondences result;
  Eigen::MatrixXd best_map;
  std::array<int, 5> best_order{};
  double best_energy = std::numeric_limits<double>::infinity();
  for (int labelling = 0; labelling < 4; ++labelling) {
    if (progress) progress("spectral: functional maps", labelling / 4.0);
    const bool swap_hands = labelling & 1, swap_feet = labelling & 2;
    const std::array<int, 5> order = {0, swap_hands ? 2 : 1, swap_hands ? 1 : 2, swap_feet ? 4 : 3, swap_feet ? 3 : 4};
    FunctionalMapSummary summary;
    if (match.functional_map.orientation_weight > 0) orientation.target = permutedBlocks(scan_orientation, order);
    const Eigen::MatrixXd functional_map =
        estimateFunctionalMap(template_small, template_shape.mass(), template_shape.area(), template_descriptors,
                              scan_small, scan_shape.mass(), scan_shape.area(), permutedBlocks(scan_descriptors, order),
                              match.functional_map, &summary, &orientation);
    const Eigen::VectorXi point_map =
        pointMapFromFunctionalMap(functional_map, template_small.eigenvectors, scan_small.eigenvectors);
    const double score = orientationScore(triples, point_map, scan_shape.mesh().vertices, scan_normals);
    result.labelling_scores[labelling] = score;
    result.labelling_energies[labelling] = summary.energy;
    if (summary.energy < best_energy) {
      best_energy = summary.energy;
      best_map = functional_map;
      best_order = order;
      result.estimation = summary;
    }
  }
  for (int l = 0; l < 5; ++l) result.scan_landmarks[l] = scan_landmarks[best_order[l]];

  ZoomOutOptions zoomout_options;
  zoomout_options.final_size = match.final_size;
  zoomout_options.step = match.zoomout_step;
  zoomout_options.sample_vertices = match.zoomout_sample_vertices;
  auto zoomout_progress = [&](const std::string&, double fraction) {
    if (progress) progress("spectral: ZoomOut", fraction);
  };
  result.zoomout =
      zoomOut(best_map, template_basis, template_shape.mass(), scan_basis, zoomout_options, zoomout_progress);
  result.template_to_scan = result.zoomout.point_map;
  result.symmetry = checkAndFixSymmetry(triples, scan_shape.mesh().vertices, scan_normals, result.template_to_scan,
                                        options.reliable_score);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace humanfit
