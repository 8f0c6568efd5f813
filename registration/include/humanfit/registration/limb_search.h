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
// with the middle joint (elbow, knee) as fitted or at each of `bends` flexions spread evenly
// over its limits (straightest to most bent: a crouch's knee is not near a standing fit's
// and the fit cannot bend it that far from a straight one), and scores every candidate
// body by a two-sided vertex distance: the mean Geman-McClure loss rho(d) = d^2 / (d^2 +
// sigma^2) of a scan sample's distances to the nearest body vertex, plus that of a body
// vertex sample's distances to the nearest scan point. The best per_limb candidates of
// each limb are kept, and two more: the best of the limb's root as fitted with the middle
// joint at each of those flexions ("bent": a forearm forward from an upper arm fitted
// hanging, which the turns from the rest bone, losing the fitted twist, outscore), and the
// limb given the other side's root and middle rotations mirrored across the body's plane
// of symmetry (a crouch's leg left straight below the body gets the fitted other leg's
// pose). They are starts: a limb turned onto
// the right part of the scan but not yet fitted usually scores worse than the wrong fit,
// so the pipeline coarse-fits them and compares the fits (registration.h), not these
// scores.

#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

struct LimbSearchOptions {
  int directions = 32;        // bone directions tried per limb
  int bends = 4;              // flexions of the middle joint tried per direction, besides the fitted one
  int per_limb = 2;           // candidates kept per limb
  int score_points = 2000;    // scan points in the score (evenly strided)
  int score_vertices = 2000;  // body vertices in the score (evenly strided)
  double sigma = 0.03;        // metres
  int num_threads = 2;        // threads scoring the candidates (the scores do not depend on it)
};

// Checks directions, bends, per_limb, score_points, score_vertices and num_threads >= 1 and
// sigma finite and > 0; throws humanfit::Error naming the field.
void validateLimbSearchOptions(const LimbSearchOptions& options);

struct LimbCandidate {
  std::string limb;           // the limb's root joint ("upperarm_l")
  std::string change;         // "turned", "bent" (the middle joint only) or "mirrored" (from the other side's limb)
  BodyParameters parameters;  // the fitted body with that limb changed
  double score = 0.0;         // the vertex score, lower is better
};

// The best per_limb turned candidates, the best bent one and the mirrored one of every limb of the default rig
// the model has (upperarm_l/r with lowerarm_l/r, thigh_l/r with calf_l/r), best score
// first; none for a model without them.
// scan: the preprocessed scan's points (metres); fitted: the fit to start from.
// Throws humanfit::Error when the scan has no points or the pose does not fit the model.
std::vector<LimbCandidate> limbCandidates(const BodyModel& model, const Points& scan, const BodyParameters& fitted,
                                          const LimbSearchOptions& options = {});

}  // namespace humanfit
