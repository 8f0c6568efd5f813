// humanfit: fit a parametric human body model to 3D scans. One subcommand per job;
// `humanfit --help` and `humanfit SUBCOMMAND --help` explain each.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.h"
#include "humanfit/version.h"

int main(int argc, char** argv) {
  CLI::App app{
      "humanfit: fit a parametric human body model (SMPL formulation) to 3D scans and register\n"
      "scans to the model's topology. Units are metres, +Y up, the body faces +Z."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "humanfit " HUMANFIT_VERSION);
  humanfit::cli::addModelCommand(app);
  humanfit::cli::addNormalsCommand(app);
  humanfit::cli::addSimulateCommand(app);
  humanfit::cli::addFitCommand(app);
  humanfit::cli::addSpectrumCommand(app);
  humanfit::cli::addMatchCommand(app);
  humanfit::cli::addRegisterCommand(app);
  humanfit::cli::addRenderCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const std::exception& error) {
    std::cerr << "humanfit: error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
