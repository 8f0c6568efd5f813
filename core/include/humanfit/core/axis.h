#pragma once
// Coordinate axes by name: "+X", "-X", "+Y", "-Y", "+Z", "-Z".
#include <Eigen/Core>
#include <optional>
#include <string>

namespace humanfit {

// The unit vector of a named axis; nullopt for any other name.
std::optional<Eigen::Vector3d> namedAxis(const std::string& name);

}  // namespace humanfit
