#pragma once
// preview.png of a registration (render/preview.h): the preprocessed scan and the
// registered mesh side by side from the front, the side and the back, in metres, the mesh
// coloured by its distance to the scan (blue 0, red 1 cm or more), the detected
// extremities (head, hands, feet) marked on the scan, the views turned with the fitted
// body's root rotation (so a scan in any orientation is seen from the body's front), and
// the title "<status>: scan to result mean M mm, p95 P mm | <scan> | <self-check reasons>"
// (the scan-to-registered statistics of report.json).

#include <string>

#include "humanfit/registration/registration.h"
#include "humanfit/render/preview.h"

namespace humanfit {

// Writes the preview of `result` to `path` (atomically). scan_name goes into the title.
// Throws humanfit::Error when the picture cannot be drawn or the file written.
PreviewFile writeRegistrationPreview(const std::string& path, const RegistrationResult& result,
                                     const std::string& scan_name, const PreviewOptions& options = {});

}  // namespace humanfit
