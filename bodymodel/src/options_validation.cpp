// The validators of the body-model options (one per struct, declared next to it).

#include <string>

#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/retarget.h"
#include "humanfit/core/internal/option_checks.h"

namespace humanfit {

using namespace option_checks;

void validateMakeHumanModelOptions(const MakeHumanModelOptions& options) {
  const std::string name = "MakeHumanModelOptions";
  requireAtLeast(name, "num_shape_components", options.num_shape_components, 1);
  // The PCA of population_size bodies has at most population_size - 1 components.
  require(options.population_size > options.num_shape_components, name, "population_size", options.population_size,
          "more than num_shape_components (" + std::to_string(options.num_shape_components) + ")");
  requireAtLeast(name, "held_out_size", options.held_out_size, 1);
}

void validateRetargetOptions(const RetargetOptions& options) {
  const std::string name = "RetargetOptions";
  requireAtLeast(name, "shape_components", options.shape_components, 0);
  requireNonNegative(name, "shape_weight", options.shape_weight);
  requireNonNegative(name, "driven_joint_weight", options.driven_joint_weight);
  requireNonNegative(name, "reported_excess", options.reported_excess);
}

}  // namespace humanfit
