#pragma once
// Partial scans: a single depth view, a scan cropped at the knees or at the waist, a scan
// with the back missing. The pipeline treats such a scan differently (registration.h):
// no spectral stage (its intrinsic map needs a whole surface), model vertices pulled to
// the scan only where it could have seen them (FitOptions::partial,
// NonrigidOptions::max_model_to_scan_distance), and a self-check of what the scan can
// support (SelfCheckOptions::partial).
//
// Detection, unless the user says (PartialMode):
//   before the fit  one-sidedness: |mean of the scan's unit outward normals| (area-weighted
//                   over the faces of a mesh). By the divergence theorem the area-weighted
//                   normals of a closed surface sum to zero; even samples of one come close
//                   (0.00-0.05 on the corpus' full scans), one depth view does not (a body
//                   seen from one side: 0.4-0.6).
//   after the fit   the fitted body explains the scan (at most suspect_unexplained_scan of
//                   it farther than far_distance) while more than suspect_unsupported_result
//                   of the body has no scan near it: the scan covers only part of a body
//                   (a crop, which one-sidedness misses).

#include <string>

#include "humanfit/registration/scan_preprocessing.h"
#include "humanfit/registration/self_check.h"

namespace humanfit {

enum class PartialMode {
  Auto,     // detected (see above)
  Partial,  // the user says the scan is partial
  Whole,    // the user says it is whole: no detection
};
// "auto", "partial", "whole". Throws humanfit::Error listing the names.
PartialMode parsePartialMode(const std::string& name);
std::string partialModeName(PartialMode mode);

struct PartialDetectionOptions {
  double one_sided_normals = 0.25;  // |mean normal| above this: partial
};

// Checks one_sided_normals in [0, 1] (the length of a mean of unit normals); throws
// humanfit::Error naming the field. partialBeforeFit calls it.
void validatePartialDetectionOptions(const PartialDetectionOptions& options);

struct PartialScan {
  bool partial = false;
  std::string reason;        // why it was (or was not) taken as partial
  double normal_mean = 0.0;  // |mean unit normal|, area-weighted for meshes
};

// |mean unit normal| of the prepared scan (area-weighted face normals for a mesh). Throws
// humanfit::Error when the scan has no normals.
double normalMeanLength(const TriangleMesh& scan);

// The decision before the fit: the user's mode, else one-sidedness.
PartialScan partialBeforeFit(const PreparedScan& scan, PartialMode mode, const PartialDetectionOptions& options = {});

// After a fit judged by `check` (a whole-scan self-check): partial when the body explains
// the scan but much of the body has no scan near it (the reason names both figures).
PartialScan partialAfterFit(const SelfCheck& check, const SelfCheckOptions& options, double normal_mean);

}  // namespace humanfit
