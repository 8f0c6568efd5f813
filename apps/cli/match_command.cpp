// `humanfit match SOURCE TARGET -o MAP.txt`: spectral point-to-point map between two meshes
// (WKS and landmark descriptors, functional map at k0, ZoomOut to k1).
//
// MAP.txt: one line per source vertex, line i holding the target vertex index of source
// vertex i. The PLY (default: MAP with extension .ply) is the target mesh coloured by the
// transferred source coordinates (source bounding box mapped to RGB), so a person can see
// whether the map is right.
// Landmarks file: one "SOURCE_VERTEX TARGET_VERTEX" pair per line (0-based), '#' comments.
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/shape_matching.h"
#include "progress_printer.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

struct MatchArguments {
  std::string source_path;
  std::string target_path;
  std::string output;
  std::string ply;
  std::string landmarks_path;
  int k = 50;
  std::string zoomout = "20:100";
  int step = 1;
  double orientation_weight = MatchOptions::defaultFunctionalMapOptions().orientation_weight;
};

std::vector<std::pair<int, int>> readLandmarks(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the landmarks file");
  std::vector<std::pair<int, int>> pairs;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    int a = 0, b = 0;
    std::string extra;
    if (!(fields >> a)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw Error(path + ": line " + std::to_string(number) + ": expected 'SOURCE_VERTEX TARGET_VERTEX', found '" +
                  line + "'");
    }
    if (!(fields >> b) || (fields >> extra)) {
      throw Error(path + ": line " + std::to_string(number) + ": expected 'SOURCE_VERTEX TARGET_VERTEX', found '" +
                  line + "'");
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}

std::pair<int, int> parseZoomOut(const std::string& text) {
  const std::size_t colon = text.find(':');
  try {
    if (colon != std::string::npos) {
      std::size_t used0 = 0, used1 = 0;
      const int k0 = std::stoi(text.substr(0, colon), &used0);
      const int k1 = std::stoi(text.substr(colon + 1), &used1);
      if (used0 == colon && used1 == text.size() - colon - 1 && k0 >= 2 && k1 >= k0) return {k0, k1};
    }
  } catch (const std::exception&) {
  }
  throw Error("--zoomout must be K0:K1 with 2 <= K0 <= K1 (e.g. 20:100), not '" + text + "'");
}

TriangleMesh readMatchMesh(const std::string& path) {
  return readScanMesh(path, "matching point clouds is not implemented yet (give a mesh)");
}

void runMatch(const MatchArguments& arguments) {
  const auto [k0, k1] = parseZoomOut(arguments.zoomout);
  MatchOptions options;
  options.descriptor_basis_size = arguments.k;
  options.initial_size = k0;
  options.final_size = k1;
  options.zoomout_step = arguments.step;
  options.functional_map.orientation_weight = arguments.orientation_weight;
  std::vector<std::pair<int, int>> landmarks;
  if (!arguments.landmarks_path.empty()) landmarks = readLandmarks(arguments.landmarks_path);
  SpectralShape source(readMatchMesh(arguments.source_path));
  SpectralShape target(readMatchMesh(arguments.target_path));
  ProgressPrinter progress;
  const MatchResult result = matchShapes(source, target, landmarks, options, progress.callback());
  writeFileAtomically(arguments.output, [&](std::ostream& out) {
    for (int i = 0; i < result.point_map.size(); ++i) out << result.point_map[i] << "\n";
  });
  // Colour each target vertex by the source position it comes from (the adjoint map).
  const Eigenbasis source_basis = source.eigenbasis(k1), target_basis = target.eigenbasis(k1);
  const Eigen::VectorXi target_to_source = pointMapFromFunctionalMap(
      result.functional_map.transpose(), target_basis.eigenvectors, source_basis.eigenvectors);
  const Points& source_vertices = source.mesh().vertices;
  const Eigen::RowVector3d low = source_vertices.colwise().minCoeff(), high = source_vertices.colwise().maxCoeff();
  TriangleMesh colored = target.mesh();
  colored.colors.resize(colored.numVertices(), 3);
  for (int j = 0; j < colored.numVertices(); ++j) {
    const Eigen::RowVector3d unit = (source_vertices.row(target_to_source[j]) - low)
                                        .cwiseQuotient((high - low).cwiseMax(Eigen::RowVector3d::Constant(1e-12)));
    for (int c = 0; c < 3; ++c) colored.colors(j, c) = static_cast<unsigned char>(255 * unit[c] + 0.5);
  }
  std::string ply = arguments.ply;
  if (ply.empty()) {
    const std::size_t dot = arguments.output.find_last_of('.');
    const std::size_t slash = arguments.output.find_last_of('/');
    ply = (dot != std::string::npos && (slash == std::string::npos || dot > slash) ? arguments.output.substr(0, dot)
                                                                                   : arguments.output) +
          ".ply";
  }
  writeMesh(colored, ply);
  std::cout << result.oneLine() << "\n"
            << "wrote " << arguments.output << " (" << result.point_map.size() << " source vertices)\n"
            << "wrote " << ply << " (target coloured by source coordinates)\n";
}

}  // namespace

void addMatchCommand(CLI::App& app) {
  auto arguments = std::make_shared<MatchArguments>();
  CLI::App* command =
      app.add_subcommand("match", "Point-to-point map between two meshes by functional maps and ZoomOut");
  command->add_option("SOURCE", arguments->source_path, std::string("Source mesh: ") + kReadFormats)
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("TARGET", arguments->target_path, "Target mesh, in the same formats")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("-o,--output", arguments->output, "Map file: target vertex of each source vertex, one per line")
      ->required();
  command->add_option("--ply", arguments->ply, "Target coloured by transferred source coordinates (default MAP.ply)");
  command->add_option("--landmarks", arguments->landmarks_path, "Corresponding vertex pairs 'SOURCE TARGET' per line")
      ->check(CLI::ExistingFile);
  command->add_option("--k", arguments->k, "Eigenpairs the descriptors use")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  command->add_option("--zoomout", arguments->zoomout, "ZoomOut from K0 to K1 (K0 ~ 20 for human bodies)")
      ->capture_default_str();
  command->add_option("--step", arguments->step, "ZoomOut basis growth per iteration")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  command
      ->add_option("--orientation-weight", arguments->orientation_weight,
                   "Weight of the term that keeps the map orientation-preserving, so not mirrored left for right "
                   "(uses the faces' winding: counter-clockwise seen from outside); 0 turns it off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->callback([arguments] { runMatch(*arguments); });
}

}  // namespace humanfit::cli
