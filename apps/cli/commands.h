#pragma once
// Each subcommand registers itself on the CLI11 app and runs through a callback.

#include <CLI/CLI.hpp>

namespace humanfit::cli {

void addModelCommand(CLI::App& app);
void addNormalsCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addFitCommand(CLI::App& app);
void addSpectrumCommand(CLI::App& app);
void addMatchCommand(CLI::App& app);
void addRegisterCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);

}  // namespace humanfit::cli
