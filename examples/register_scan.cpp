// The registration pipeline through the library API, stage by stage (what `humanfit
// register` and registerScan do in one call):
//
//   register_scan SCAN OUTDIR [MODEL.npz]
//   register_scan --simulate OUTDIR [MODEL.npz]   (registers a simulated remeshed scan
//                                                   and prints the error against the truth)
//
// Writes OUTDIR/registered.ply, fitted.ply, params.json, correspondences.txt, error.ply
// and report.json, and prints one line per stage.
#include <iostream>
#include <string>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/registration.h"
#include "humanfit/registration/registration_outputs.h"

using namespace humanfit;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: register_scan SCAN|--simulate OUTDIR [MODEL.npz]\n";
    return 2;
  }
  try {
    const std::string scan_path = argv[1], output = argv[2];
    const BodyModel model = loadBodyModel(modelPathOrDefault(argc > 3 ? argv[3] : ""));

    // The scan: a file, or a random body scanned into a mesh of another connectivity.
    TriangleMesh scan;
    Points truth;
    if (scan_path == "--simulate") {
      VirtualScanOptions options;
      options.mode = ScanMode::RemeshedSurface;
      options.remesh_vertices = 8000;
      options.noise_mm = 2.0;
      const VirtualScan simulated = virtualScanOfBody(model, randomPlausibleBody(model, 3), options);
      scan = simulated.mesh();
      scan.normals.resize(0, 3);  // real scans come without them
      truth = simulated.surface.vertices;
    } else {
      scan = fileHasFaces(scan_path) ? readMesh(scan_path) : TriangleMesh{readPointCloud(scan_path).points, {}, {}, {}};
    }

    // What the pipeline needs of the model, once per model (eigenbasis, landmarks, ...).
    const RegistrationTemplate model_template(model);
    RegistrationOptions options;

    // 1. Preprocess: units, cleaning, outward normals, a 6000-vertex working shape.
    const PreparedScan prepared = preprocessScan(scan, model_template.mesh(), options.preprocess);
    std::cout << prepared.summary.oneLine() << "\n";

    // 2. Head, hands and feet on the scan (hands and feet unordered).
    const ExtremityResult extremities = scanExtremities(prepared);

    // 3. Template-to-scan map: functional map, ZoomOut, left/right check.
    const SpectralCorrespondences map = spectralStage(model_template, prepared, extremities.extremities);
    std::cout << "spectral map: " << map.oneLine() << "\n";

    // 4. (and 5.) The model fitted to the map's correspondences starts the chamfer fit and
    // the non-rigid refinement; registerScan runs them. Starting it from the map's fit:
    std::map<int, Eigen::Vector3d> correspondences;
    for (Eigen::Index v = 0; v < map.template_to_scan.size(); v += 10) {
      if (map.template_to_scan[v] >= 0)
        correspondences[int(v)] = prepared.mesh.vertices.row(map.template_to_scan[v]).transpose();
    }
    const FitResult first_fit = fitToCorrespondences(model, prepared, correspondences, options.correspondence_fit);
    std::cout << "fit to the map: " << 1000 * first_fit.residual_distances.mean() << " mm mean scan distance\n";
    options.initial_fit = first_fit.parameters;  // replaces steps 2-4a inside registerScan
    const RegistrationResult result = registerScan(model_template, scan, options);
    std::cout << result.summary();

    writeRegistrationOutputs(output, model_template, scan, scan_path, result);
    if (truth.rows() > 0) {
      std::cout << "mean vertex error against the truth: fitted "
                << 1000 * (result.fitted.vertices - truth).rowwise().norm().mean() << " mm, registered "
                << 1000 * (result.registered.vertices - truth).rowwise().norm().mean() << " mm\n";
    }
    std::cout << "results in " << output << "\n";
  } catch (const std::exception& error) {
    std::cerr << "register_scan: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
