#pragma once
// The files a registration leaves in its output folder (issue 6, step 6):
//
//   registered.ply       the refined mesh (model topology, or the subdivided template's)
//   fitted.ply           the fitted body model alone (model topology)
//   params.json          the body parameters (bodymodel/pose_io.h layout; metres)
//   correspondences.txt  one line per input scan vertex, in the scan's order:
//                        "vertex face b0 b1 b2 distance": the face of registered.ply (= of
//                        the template unless subdivided) holding the closest point, its
//                        barycentric coordinates, and the distance in the scan's units
//   error.ply            the scan coloured by that distance, blue (0) to red (1 cm and
//                        more, in metres of the preprocessed scan); point clouds also carry
//                        it as a "distance" vertex property
//   report.json          status (the self-check's: ok, suspect or failed) and self_check
//                        (reasons and measures), whether the scan was taken as partial
//                        and why, timings and details per stage, the ranked start
//                        hypotheses, error statistics over the points preprocessing kept
//                        (with the count set aside) and over every input point
//
// Every file is written atomically (core/atomic_file.h), report.json last, after an old
// report.json is removed: a folder whose report.json exists and has a status is complete
// (registrationOutputsComplete), even after an interrupted rerun.

#include <string>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/registration/batch.h"
#include "humanfit/registration/registration.h"

namespace humanfit {

// The output file names, report.json last.
const std::vector<std::string>& registrationOutputFiles();

// Writes the outputs into `directory` (created if missing).
// Inputs:
//   scan        the input scan, as given to registerScan (input coordinates)
//   scan_path   recorded in report.json
// Throws humanfit::Error when a file cannot be written.
void writeRegistrationOutputs(const std::string& directory, const RegistrationTemplate& model_template,
                              const TriangleMesh& scan, const std::string& scan_path, const RegistrationResult& result);

// True when directory/report.json parses, has "status" ok, suspect or failed (a registration
// that ran to the end, whatever its self-check said) and every output file exists.
bool registrationOutputsComplete(const std::string& directory);

// The batch summary's fields of a registration: check (the status), check_reasons,
// mean_distance and p95_distance (scan units, over the points preprocessing kept),
// set_aside_points, partial ("yes" or "no").
BatchFields registrationFields(const RegistrationResult& result);

// The same fields of a complete folder, read back from its report.json (those it has).
// Throws humanfit::Error when report.json cannot be read.
BatchFields registrationCheckFields(const std::string& directory);

}  // namespace humanfit
