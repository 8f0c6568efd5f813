#pragma once
// Initial alignment of a body model to a scan in any orientation (and, optionally, scale).
//
// The scan's principal axis of largest variance is taken as the up axis; candidate model
// orientations map the model's +Y to either sign of it and the model's facing +Z to
// num_rotations directions about it. Each candidate is refined by a few rigid ICP
// iterations (scan point -> closest point of the model surface, then the best rigid or
// similarity transform, Umeyama 1991) on a subset of the scan, and scored by the 90%
// trimmed mean squared distance scan -> model plus (unless partial) model -> scan (see
// `outliers` for scans with gross outliers). The
// best candidate is returned as body parameters: root rotation, translation and scale
// (the model posed and shaped as `start`), together with the best candidate facing the
// other way (facing directions more than 90 degrees apart): a rest-pose model scores a
// scan of a posed body facing backwards almost as well as facing forwards (2 of 12
// random bodies picked the backwards one), so the fitter tries both (fitter.h).

#include <Eigen/Core>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

struct InitialAlignmentOptions {
  int num_rotations = 8;   // candidate facing directions about the up axis
  int icp_iterations = 4;  // rigid ICP iterations per candidate
  int max_points = 1500;   // scan points used (evenly strided subset)
  bool fit_scale = false;  // similarity (scale from the height, then refined) vs rigid
  bool partial = false;    // score by scan -> model only
  // Map the start mesh's own principal axes (largest variance, then second) onto the
  // scan's instead of the model's +Y and +Z: for starts whose long axis is not +Y (a
  // sitting or crouching body). The height ratio is then measured along that axis.
  bool axes_from_start = false;
  // Scans with gross outliers: each ICP step fits only the pairs shorter than
  // outliers_cutoff_factor robust standard deviations (1.4826 times the median length), at
  // least outliers_min_cutoff metres (a trimmed ICP, cf. Chetverikov et al. 2002, as the
  // fitter's outliers mode trims its pairs), and candidates are scored by the closest half
  // of the pairs.
  bool outliers = false;
  double outliers_cutoff_factor = 3.0;
  double outliers_min_cutoff = 0.1;
  // The scan's up direction when known (a depth camera held upright; zero: unknown):
  // candidates that turn the model's +Y more than acos(min_up_cosine) from it (upside
  // down; the default still allows a lying body) are not considered.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  double min_up_cosine = -0.3;
};

// Checks num_rotations and icp_iterations >= 1, max_points >= 3, up finite, min_up_cosine
// in [-1, 1] and, with outliers, outliers_cutoff_factor finite and > 0 and
// outliers_min_cutoff finite and >= 0; throws humanfit::Error naming the field.
// alignBodyToScan calls it.
void validateInitialAlignmentOptions(const InitialAlignmentOptions& options);

struct InitialAlignment {
  BodyParameters parameters;    // start with the root rotation, translation, scale replaced
  double score = 0.0;           // trimmed mean squared distance of the best candidate, m^2
  BodyParameters reversed;      // the best candidate facing away from `parameters` (the same
  double reversed_score = 0.0;  // as parameters, with an infinite score, if none faces away)
  double height_ratio = 1.0;    // scan extent along the up axis / model extent along +Y
};

// Inputs:
//   model  the body model
//   scan   #P by 3 scan points, #P >= 3
//   start  parameters whose shape and non-root pose are kept (usually the rest pose)
//   scan_normals  empty, or #P by 3 unit outward normals: then a scan point whose closest
//          model face faces the other way scores as 5 cm away at least (a body turned so
//          that a one-sided view lies on its surface the wrong way round)
// Throws humanfit::Error on fewer than 3 points, invalid options, or normals of another count.
InitialAlignment alignBodyToScan(const BodyModel& model, const Points& scan, const BodyParameters& start,
                                 const InitialAlignmentOptions& options = {}, const Points& scan_normals = Points());

}  // namespace humanfit
