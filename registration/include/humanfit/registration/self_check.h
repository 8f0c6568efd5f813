#pragma once
// A registration's check of itself, from measures that need no ground truth:
//
//   scan left unexplained      scan points farther than far_distance from the result, and
//                              farther than deep_distance (a limb of the scan left without
//                              body, not a hand's worth of scan a little off)
//   result left unsupported    result vertices farther than far_distance from the scan,
//                              over the whole body and per part (a hand off the scan)
//   limbs through the body     vertices of one body part deeper than penetration_depth
//                              inside a part that is not its neighbour in the skeleton
//   joints at their limits     joints the fit pushed past defaultJointLimits
//   a pose far from the prior  the pose prior's Mahalanobis distance per joint
//   a shape far from the prior the mean squared shape coefficient (betas ~ N(0, I))
//
// A wrong registration (a limb in the wrong part of the scan, a body turned round, a
// limb left outside the scan) shows in the first two as scan with no body near it and body
// with no scan near it; the others catch results that fit the surface by bending the body
// in ways a person cannot.
//
// The status is `failed` when a measure is past its failed_* bound, else `suspect` when
// one is past its suspect bound, else `ok`; every bound passed gives one reason, naming
// the measure and its value. Distances are in metres of the preprocessed scan.

#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

enum class RegistrationStatus { Ok, Suspect, Failed };
// "ok", "suspect", "failed".
std::string registrationStatusName(RegistrationStatus status);

struct SelfCheckOptions {
  double far_distance = 0.02;  // metres
  // Fractions of the scan's points left unexplained (farther than far_distance).
  double suspect_unexplained_scan = 0.03;
  double failed_unexplained_scan = 0.15;
  // Fraction of the scan's points farther than deep_distance from the result. On the pose
  // corpus (20k-point scans), the registrations within 1 cm at the 95th percentile leave at
  // most 0.005% of the scan that far; forearms bent forward and fitted hanging leave 0.9%.
  double deep_distance = 0.05;  // metres
  double suspect_deep_unexplained_scan = 0.005;
  // Fractions of the result's vertices without scan near them. A complete scan still
  // misses the soles, the armpits and between the fingers, and four depth views of a
  // crouching or lying body up to 15% of it (the true bodies of the pose corpus), so this
  // is looser.
  double suspect_unsupported_result = 0.16;
  double failed_unsupported_result = 0.3;
  // The same per part of the fitted body (parts as below, with at least min_part_vertices
  // vertices): a hand or foot whose vertices are mostly off the scan is misplaced even when
  // the whole body's fraction stays small. Four depth views of the corpus's true bodies
  // leave up to 46% of a part (the pelvis of a sitting body) unseen.
  double suspect_unsupported_part = 0.6;
  int min_part_vertices = 100;
  // Interpenetration. A vertex belongs to the part of its largest skinning weight's joint
  // (finger joints count as their hand). It is inside part B when B's vertex nearest to it
  // is between penetration_depth and max_penetration_search away, straight behind it
  // (against its normal, within 37 degrees); only parts at least min_tree_distance bones
  // apart are compared (neighbours overlap at every bent joint). A pair is reported when
  // more than suspect_penetrating_vertices vertices of one part are inside the other.
  double penetration_depth = 0.02;
  double max_penetration_search = 0.12;
  int min_tree_distance = 3;
  int suspect_penetrating_vertices = 150;
  std::vector<std::string> finger_prefixes = {"thumb_", "index_", "middle_", "ring_", "pinky_"};
  // Partial scans (single views, cropped scans): the result-to-scan measures (whole body
  // and per part) count only the vertices the scan could have seen, those whose nearest
  // scan point is within partial_reach_distance (metres) and whose normal agrees with that
  // point's (less than 60 degrees apart); the scan-to-result measure is unchanged.
  bool partial = false;
  double partial_reach_distance = 0.1;
  double partial_normal_cosine = 0.5;
  // Joints past their limits by more than this (radians) are reported.
  double limit_tolerance = 0.1;
  int suspect_joints_at_limits = 1;
  // Mean squared Mahalanobis distance per pose value of the non-root, non-finger joints.
  double suspect_prior_distance = 4.0;
  // Mean squared shape coefficient of the fitted betas (about 1 for people drawn from the
  // model's population; 3 is passed by one in a thousand of them with 10 betas). A fit that
  // explains the surface with a far-fetched shape has the body's parts in the wrong places:
  // arms overhead fitted with a short torso and long arms, the shoulders 4 to 8 cm off.
  double suspect_shape_distance = 3.0;
};

// Checks the distances finite and >= 0 (far_distance > 0), the shares of points and
// vertices in [0, 1], the counts >= 0, partial_normal_cosine in [-1, 1]; throws
// humanfit::Error naming the field. checkRegistration and partialAfterFit call it.
void validateSelfCheckOptions(const SelfCheckOptions& options);

struct PenetratingParts {
  std::string part, through;  // joint names: the part whose vertices are inside `through`
  int vertices = 0;
  double deepest = 0.0;  // metres
};

struct UnsupportedPart {
  std::string part;       // joint name
  double fraction = 0.0;  // of its vertices farther than far_distance from the scan
};

struct SelfCheckMeasures {
  double scan_to_result_mean = 0, scan_to_result_p95 = 0;
  double unexplained_scan_fraction = 0;       // farther than far_distance
  double deep_unexplained_scan_fraction = 0;  // farther than deep_distance
  double result_to_scan_mean = 0, result_to_scan_p95 = 0;
  double unsupported_result_fraction = 0;          // partial: of the vertices the scan could have seen
  std::vector<UnsupportedPart> unsupported_parts;  // past suspect_unsupported_part, worst first
  std::vector<PenetratingParts> penetrations;      // worst first
  std::vector<std::string> joints_at_limits;
  double prior_distance = 0;
  double shape_distance = 0;  // mean squared beta (0 without betas)
};

struct SelfCheck {
  RegistrationStatus status = RegistrationStatus::Ok;
  std::vector<std::string> reasons;  // one per bound passed, e.g. "12.3% of the scan ..."
  SelfCheckMeasures measures;
  std::string oneLine() const;  // "ok" or "suspect: reason; reason"
};

// Inputs:
//   model       the body model the result was fitted with
//   scan        the preprocessed scan (metres); faces, when it has them, give point-to-surface
//               distances for the result-to-scan direction, else nearest points
//   result      the registered mesh (any topology, the scan's frame): the distance measures
//   parameters  the fitted body parameters: the pose measures, and the interpenetration
//               of the body they give (model topology)
// Throws humanfit::Error when the scan or the result has no points, or the parameters do
// not fit the model.
SelfCheck checkRegistration(const BodyModel& model, const TriangleMesh& scan, const TriangleMesh& result,
                            const BodyParameters& parameters, const SelfCheckOptions& options = {});

}  // namespace humanfit
