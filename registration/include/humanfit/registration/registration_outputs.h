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
//   preview.png          the scan and the result side by side from the front, the side
//                        and the back (registration_preview.h); optional, so not among
//                        registrationOutputFiles()
//   report.json          status (the self-check's: ok, suspect or failed) and self_check
//                        (reasons and measures), whether the scan was taken as partial
//                        and why, timings and details per stage, the ranked start
//                        hypotheses, error statistics over the points preprocessing kept
//                        (with the count set aside) and over every input point, and
//                        "preview": the picture's file, size, bytes and seconds, or why
//                        there is none
//
// Every file is written atomically (core/atomic_file.h), report.json last, after an old
// report.json is removed: a folder whose report.json exists and has a status is complete
// (registrationOutputsComplete), even after an interrupted rerun.

#include <string>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/registration/batch.h"
#include "humanfit/registration/registration.h"
#include "humanfit/render/preview.h"

namespace humanfit {

// The output file names, report.json last.
const std::vector<std::string>& registrationOutputFiles();

struct RegistrationOutputOptions {
  // Write preview.png (report.json states what it took). An older preview.png in the folder
  // is removed first either way, so the folder never shows another run's picture.
  bool preview = true;
  PreviewOptions preview_options;
};

// Checks the preview options (validatePreviewOptions) when a preview is drawn; throws
// humanfit::Error naming the field. writeRegistrationOutputs calls it.
void validateRegistrationOutputOptions(const RegistrationOutputOptions& options);

// What the preview cost, or why there is none.
struct RegistrationPreviewOutcome {
  bool written = false;
  PreviewFile file;   // when written
  std::string error;  // when drawing it failed (the other outputs are written all the same)
};

// Writes the outputs into `directory` (created if missing).
// Inputs:
//   scan        the input scan, as given to registerScan (input coordinates)
//   scan_path   recorded in report.json
// A preview that cannot be drawn or written is reported (the outcome's error, report.json's
// preview.error) rather than thrown, so the registration's outputs are kept.
// Throws humanfit::Error when a file cannot be written.
RegistrationPreviewOutcome writeRegistrationOutputs(const std::string& directory,
                                                    const RegistrationTemplate& model_template,
                                                    const TriangleMesh& scan, const std::string& scan_path,
                                                    const RegistrationResult& result,
                                                    const RegistrationOutputOptions& options = {});

// True when directory/report.json parses, has "status" ok, suspect or failed (a registration
// that ran to the end, whatever its self-check said) and every output file exists.
bool registrationOutputsComplete(const std::string& directory);

// The batch summary's fields of a registration: check (the status), check_reasons,
// mean_distance and p95_distance (scan units, over the points preprocessing kept),
// set_aside_points, partial ("yes" or "no").
BatchFields registrationFields(const RegistrationResult& result);

// The batch record of a complete folder, read back from its report.json: its seconds (the
// registration's time; 0 when absent) and registrationFields' fields (those it has), with
// the values registrationFields gave when the folder was written.
// Throws humanfit::Error when report.json cannot be read.
BatchRecord registrationRecord(const std::string& directory);

}  // namespace humanfit
