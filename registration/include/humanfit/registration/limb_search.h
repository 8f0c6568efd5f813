#pragma once
// A discrete search over the limbs of a fitted body, for the fits that local descent left
// with a limb in the wrong place (an arm hanging along the leg while the scan's arm
// reaches forward, a hand folded into the knee).
//
// The chamfer fit moves a limb only as far as its nearest scan points pull it, so a limb
// that starts on the wrong part of the scan stays there. For each limb (upper arm with its
// forearm, thigh with its calf), the search turns the limb's root joint so that its bone
// points along each of `directions` directions spread evenly over the sphere (in the
// parent's frame; the smallest rotation from the rest bone, clamped to the joint limits),
// with the middle joint (elbow, knee) as fitted or straight, and scores every candidate
// body by a two-sided vertex distance: the mean Geman-McClure loss rho(d) = d^2 / (d^2 +
// sigma^2) of a scan sample's distances to the nearest body vertex, plus that of a body
// vertex sample's distances to the nearest scan point. The best per_limb candidates of
// each limb are starts: a limb turned onto the right part of the scan but not yet fitted
// usually scores worse than the wrong fit, so the pipeline coarse-fits them and compares
// the fits (registration.h), not these scores.

#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

struct LimbSearchOptions {
  int directions = 32;        // bone directions tried per limb
  int per_limb = 2;           // candidates kept per limb
  int score_points = 2000;    // scan points in the score (evenly strided)
  int score_vertices = 2000;  // body vertices in the score (evenly strided)
  double sigma = 0.03;        // metres
};

// Checks directions, per_limb, score_points and score_vertices >= 1 and sigma finite and
// > 0; throws humanfit::Error naming the field.
void validateLimbSearchOptions(const LimbSearchOptions& options);

struct LimbCandidate {
  std::string limb;           // the root joint turned ("upperarm_l")
  BodyParameters parameters;  // the fitted body with that limb turned
  double score = 0.0;         // the vertex score, lower is better
};

// The best per_limb candidates of every limb of the default rig the model has (upperarm_l/r
// with lowerarm_l/r, thigh_l/r with calf_l/r), best first; none for a model without them.
// scan: the preprocessed scan's points (metres); fitted: the fit to start from.
// Throws humanfit::Error when the scan has no points or the pose does not fit the model.
std::vector<LimbCandidate> limbCandidates(const BodyModel& model, const Points& scan, const BodyParameters& fitted,
                                          const LimbSearchOptions& options = {});

}  // namespace humanfit
