#pragma once
// Private to humanfit_bodymodel: a population of MakeHuman bodies, sampled at random from
// the macro targets (multilinear blend, macro.json) and the local targets of the body
// regions, for the PCA shape space and the joint regressor fit.
//
// Sampling distributions (one std::mt19937 stream, uniform and normal variates derived
// from its raw 32-bit output so the same seed gives the same bodies on every platform):
//   gender        uniform [0, 1] (0 female, 1 male)
//   age           uniform in years over [18, 90] (adults) or [5, 90] (include_children),
//                 mapped to MakeHuman's age value (1 y -> 0, 11 y -> 0.1875, 25 y -> 0.5,
//                 90 y -> 1, piecewise linear)
//   muscle,weight normal(0.5, 0.2) clipped to [0, 1] (most people are near average)
//   height        uniform [0.25, 0.7]: [0, 1] spans 1.2 m to 2.45 m bodies; this keeps
//                 about 1.41..1.88 m (female) and 1.54..2.02 m (male)
//   proportions, cupsize, firmness   uniform [0, 1]
//   race          Dirichlet(1, 1, 1) over (african, asian, caucasian)
//   local         each modifier independently active with probability 0.3, value
//                 uniform [-0.5, 0.5] (negative: decr target, positive: incr target)

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "humanfit/core/progress.h"
#include "makehuman_assets.h"
#include "makehuman_targets.h"

namespace humanfit {
namespace makehuman {

struct MacroValues {
  double gender = 0.5;
  double age = 0.5;
  double muscle = 0.5;
  double weight = 0.5;
  double height = 0.5;
  double proportions = 0.5;
  double cupsize = 0.5;
  double firmness = 0.5;
  std::array<double, 3> race = {1.0 / 3, 1.0 / 3, 1.0 / 3};  // african, asian, caucasian
};

struct BodyParameters {
  MacroValues macro;
  std::vector<std::pair<int, double>> local_values;  // (index into the modifier list, value in [-1, 1])
};

// MakeHuman's age value of an age in years (see above).
double ageValueOfYears(double years);

// `count` bodies from the distributions above. Deterministic in `seed`.
std::vector<BodyParameters> sampleBodyParameters(int count, unsigned seed, bool include_children,
                                                 int num_local_modifiers);

struct WeightedTarget {
  std::string name;  // TargetLibrary name
  double weight = 0;
};

// The targets a body is made of, with their weights: every macro combination's label
// products (a combination whose file does not exist contributes nothing, as in MakeHuman),
// then the local modifiers. Deterministic order.
std::vector<WeightedTarget> bodyTargets(const BodyParameters& body, const MacroDefinition& macros,
                                        const std::vector<LocalModifier>& modifiers, const TargetLibrary& library);

// Everything the sampler reads from the assets folder.
struct MakeHumanShapeAssets {
  BaseMesh base_mesh;
  MacroDefinition macros;
  std::vector<LocalModifier> modifiers;
  TargetLibrary targets;
};

// Reads base.obj, macro.json, target.json and lists the target files.
MakeHumanShapeAssets readShapeAssets(const std::string& assets_directory);

struct Population {
  // N by 3*kBodyVertexCount: row s is body s's skin vertices (x0,y0,z0,x1,...), metres.
  // Single precision keeps 1700 bodies at ~270 MB; 1e-7 relative is far below a micron.
  Eigen::MatrixXf body_vertices;
  // N by 3*#P: row s holds the mean position of each vertex set of `point_vertex_sets`
  // (the rig's joint cubes), computed on all vertices of body s, so helper vertices that
  // targets move are accounted for. Metres.
  Eigen::MatrixXd point_positions;
};

// Builds every body (base mesh + weighted target offsets, all vertices) on two threads.
// Loads the targets it needs into assets.targets first.
Population composeBodies(const std::vector<BodyParameters>& bodies, MakeHumanShapeAssets& assets,
                         const std::vector<std::vector<int>>& point_vertex_sets, const ProgressCallback& progress = {});

}  // namespace makehuman
}  // namespace humanfit
