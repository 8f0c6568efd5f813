// Simulates a scan of a random body with the virtual scanner, fits the body model to it
// from the rest pose, and prints how far the fitted body is from the true one.
//
//   fit_scan [MODEL.npz [FITTED.ply]]   (default model: the build's default model or
//                                        $HUMANFIT_MODEL; "" picks it too)
//
// Prints the fit's per-stage summary, then "mean vertex error: E mm" (the mean distance
// between corresponding vertices of the fitted and the true body). With FITTED.ply, also
// writes the fitted body there.
#include <iostream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"

int main(int argc, char** argv) {
  try {
    const humanfit::BodyModel model = humanfit::loadBodyModel(humanfit::modelPathOrDefault(argc > 1 ? argv[1] : ""));

    // A random plausible body (seed 7: shape, pose, a heading about +Y), scanned as 3000
    // points drawn uniformly from its surface with 2 mm of noise.
    const humanfit::BodyParameters truth = humanfit::randomPlausibleBody(model, 7);
    humanfit::VirtualScanOptions scan_options;
    scan_options.num_points = 3000;
    scan_options.noise_mm = 2.0;
    scan_options.seed = 7;
    const humanfit::VirtualScan scan = humanfit::virtualScanOfBody(model, truth, scan_options);

    // The fit starts from the rest pose (no initial parameters) and aligns it first.
    humanfit::FitInput input;
    input.points = scan.cloud.points;
    const humanfit::Fitter fitter(model);
    const humanfit::FitResult fit = fitter.fit(input);

    // The true body, posed as the scanner posed it.
    const humanfit::TriangleMesh expected = humanfit::posedMesh(model, truth);
    const double error = (fit.mesh.vertices - expected.vertices).rowwise().norm().mean();
    std::cout << fit.summary() << "mean vertex error: " << 1000.0 * error << " mm\n";
    if (argc > 2) humanfit::writeMesh(fit.mesh, argv[2]);
  } catch (const std::exception& error) {
    std::cerr << "fit_scan: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
