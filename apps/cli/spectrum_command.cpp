// `humanfit spectrum MESH -k 100 -o OUT`: Laplace-Beltrami eigenpairs of a mesh.
//
// OUT ending in .npz gets arrays "eigenvalues" (k) and "eigenvectors" (#V by k, float64).
// Any other OUT gets the text format:
//   line 1:   "# humanfit spectrum <#V> <k>"
//   line 2:   the k eigenvalues, ascending, separated by spaces
//   then #V lines, line i holding the k eigenvector entries of vertex i
// (shortest round-trip decimal text). Eigenvectors are M-orthonormal for the chosen mass.
#include <charconv>
#include <iostream>
#include <memory>

#include "commands.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/core/npz.h"
#include "humanfit/spectral/spectral_shape.h"
#include "progress_printer.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

struct SpectrumArguments {
  std::string mesh_path;
  int count = 100;
  std::string output;
  std::string ply;
  int color_function = 1;
  std::string mass = "voronoi";
};

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// Diverging blue-white-red colour of a value in [-1, 1].
Eigen::Matrix<unsigned char, 1, 3> divergingColor(double value) {
  const double t = std::max(-1.0, std::min(1.0, value));
  const double r = t > 0 ? 1.0 : 1.0 + t, g = 1.0 - std::abs(t), b = t < 0 ? 1.0 : 1.0 - t;
  return Eigen::Matrix<unsigned char, 1, 3>(static_cast<unsigned char>(255 * r + 0.5),
                                            static_cast<unsigned char>(255 * g + 0.5),
                                            static_cast<unsigned char>(255 * b + 0.5));
}

void writeSpectrum(const Eigenbasis& basis, const std::string& path) {
  const int n = static_cast<int>(basis.eigenvectors.rows()), k = basis.size();
  if (endsWith(path, ".npz")) {
    NpyArray values, vectors;
    values.shape = {static_cast<std::size_t>(k)};
    values.numbers.assign(basis.eigenvalues.data(), basis.eigenvalues.data() + k);
    vectors.shape = {static_cast<std::size_t>(n), static_cast<std::size_t>(k)};
    vectors.numbers.resize(static_cast<std::size_t>(n) * k);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < k; ++j) vectors.numbers[static_cast<std::size_t>(i) * k + j] = basis.eigenvectors(i, j);
    }
    writeNpz(path, {{"eigenvalues", values}, {"eigenvectors", vectors}});
    return;
  }
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# humanfit spectrum " << n << " " << k << "\n";
    for (int j = 0; j < k; ++j) out << (j ? " " : "") << shortest(basis.eigenvalues[j]);
    out << "\n";
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < k; ++j) out << (j ? " " : "") << shortest(basis.eigenvectors(i, j));
      out << "\n";
    }
  });
}

void runSpectrum(const SpectrumArguments& arguments) {
  TriangleMesh mesh = readScanMesh(arguments.mesh_path, "point-cloud spectra are not implemented yet (give a mesh)");
  SpectralShapeOptions shape_options;
  if (arguments.mass == "voronoi") shape_options.mass_type = MassType::Voronoi;
  else if (arguments.mass == "barycentric") shape_options.mass_type = MassType::Barycentric;
  else if (arguments.mass == "full") shape_options.mass_type = MassType::Full;
  else throw Error("--mass must be voronoi, barycentric or full, not '" + arguments.mass + "'");
  if (!arguments.ply.empty() && (arguments.color_function < 0 || arguments.color_function >= arguments.count)) {
    throw Error("--color-function " + std::to_string(arguments.color_function) + " must be in [0, " +
                std::to_string(arguments.count) + ") (eigenfunction index; 0 is the constant)");
  }
  SpectralShape shape(std::move(mesh), shape_options);
  ProgressPrinter progress;
  progress.callback()("eigenpairs", -1);
  const Eigenbasis basis = shape.eigenbasis(arguments.count);
  writeSpectrum(basis, arguments.output);
  std::cout << basis.summary.oneLine() << "\n";
  if (shape.laplacianSummary().skipped_faces > 0) {
    std::cout << "skipped " << shape.laplacianSummary().skipped_faces << " degenerate faces\n";
  }
  std::cout << "wrote " << arguments.output << "\n";
  if (!arguments.ply.empty()) {
    TriangleMesh colored = shape.mesh();
    const Eigen::VectorXd phi = basis.eigenvectors.col(arguments.color_function);
    const double scale = std::max(phi.cwiseAbs().maxCoeff(), 1e-300);
    colored.colors.resize(colored.numVertices(), 3);
    for (int i = 0; i < colored.numVertices(); ++i) colored.colors.row(i) = divergingColor(phi[i] / scale);
    writeMesh(colored, arguments.ply);
    std::cout << "wrote " << arguments.ply << " (coloured by eigenfunction " << arguments.color_function << ")\n";
  }
}

}  // namespace

void addSpectrumCommand(CLI::App& app) {
  auto arguments = std::make_shared<SpectrumArguments>();
  CLI::App* command = app.add_subcommand(
      "spectrum", "Laplace-Beltrami eigenpairs of a mesh (cotangent Laplacian, shift-invert Lanczos)");
  command->add_option("MESH", arguments->mesh_path, std::string("Input mesh: ") + kReadFormats)
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("-k,--count", arguments->count, "Number of eigenpairs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  command
      ->add_option(
          "-o,--output", arguments->output,
          "Output: .npz (arrays eigenvalues, eigenvectors) or text (header line, eigenvalues, one row per vertex)")
      ->required();
  command->add_option("--mass", arguments->mass, "Mass matrix: voronoi, barycentric or full")->capture_default_str();
  command->add_option("--ply", arguments->ply,
                      "Also write the mesh coloured by one eigenfunction (blue - white - red)");
  command->add_option("--color-function", arguments->color_function, "Eigenfunction shown in --ply")
      ->capture_default_str();
  command->callback([arguments] { runSpectrum(*arguments); });
}

}  // namespace humanfit::cli
