// Fits the default body model to a scan file and writes the fitted body: the program of the
// README's "Use it as a library", built against the installed package by
// examples/standalone/CMakeLists.txt.
//
//   fit_scan_file SCAN [FITTED.ply]   (default: fitted.ply; default model: defaultModelPath())
//
// Prints the fit's per-stage summary and the fitted parameters (the params.json layout).
#include <iostream>

#include "humanfit/humanfit.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: fit_scan_file SCAN [FITTED.ply]\n";
    return 2;
  }
  try {
    const humanfit::BodyModel model = humanfit::loadBodyModel(humanfit::defaultModelPath());
    humanfit::FitInput input;
    input.points = humanfit::readPointCloud(argv[1]).points;
    const humanfit::FitResult fit = humanfit::Fitter(model).fit(input);
    std::cout << fit.summary() << humanfit::bodyParametersToJson(model, fit.parameters).dump(2) << "\n";
    humanfit::writeMesh(fit.mesh, argc > 2 ? argv[2] : "fitted.ply");
  } catch (const humanfit::Error& error) {
    std::cerr << "fit_scan_file: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
