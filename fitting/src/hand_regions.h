#pragma once
// The fitter's fingers stage (FitStageOptions::fit_fingers): which joints and vertices make
// up each hand, and which hands a scan resolves well enough to fit their fingers.
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

// The hands of a model: a hand is a joint that is not stiff (FitOptions::
// stiff_joint_prefixes) but has stiff children (the wrist), with the stiff joints below it.
struct HandRegions {
  std::vector<int> hand_of_joint;   // #J: the hand joint a joint belongs to, -1 for the rest
  std::vector<int> hand_of_vertex;  // #V: hand_of_joint of the vertex's dominant joint
  std::vector<int> hands;           // the hand joints, in joint order

  HandRegions(const BodyModel& model, const std::vector<std::string>& stiff_prefixes);
};

// The hands one fingers stage fits.
struct ResolvedHands {
  std::vector<char> free_joint;         // #J: the joints of the hands fitted (wrists and fingers)
  std::vector<int> vertices;            // ascending: the vertices of the hands fitted
  std::vector<Eigen::Index> scan_rows;  // ascending: scan points within reach of them
  std::string detail;                   // per hand: fitted or not, and why
};

// A hand is fitted when at least min_points scan points lie within 1 cm of its vertices
// (posed as `vertices`): fewer cannot pin its 15 joints (a 4,000-point scan of a body
// leaves about 90 per hand, a 50,000-point one about 1,000). Scan points within 3 cm of a
// fitted hand's vertices join the stage's data (the fingers move less than that from a
// body fit); of more than max_points_per_hand such points (0: no limit) an evenly strided
// subset of that many joins, so that a dense scan's hands do not set the stage's cost.
ResolvedHands resolvedHands(const BodyModel& model, const HandRegions& regions, const Points& vertices,
                            const KdTree& scan_tree, int min_points, int max_points_per_hand);

}  // namespace humanfit
