// Build-time tool: writes the default model from the MakeHuman assets.
// Usage: humanfit-build-default-model ASSETS_DIR OUT.npz REPORT.json
#include <iostream>

#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " ASSETS_DIR OUT.npz REPORT.json\n";
    return 2;
  }
  try {
    humanfit::MakeHumanModelOptions options;
    options.assets_directory = argv[1];
    const humanfit::MakeHumanModel built = humanfit::buildMakeHumanModel(options);
    humanfit::saveBodyModel(built.model, argv[2]);
    humanfit::writeMakeHumanReport(built.report, argv[3]);
    std::cout << built.report.summary();
  } catch (const std::exception& error) {
    std::cerr << "error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
