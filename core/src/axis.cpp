#include "humanfit/core/axis.h"

namespace humanfit {

std::optional<Eigen::Vector3d> namedAxis(const std::string& name) {
  if (name.size() != 2 || (name[0] != '+' && name[0] != '-') || name[1] < 'X' || name[1] > 'Z') return std::nullopt;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  axis[name[1] - 'X'] = name[0] == '+' ? 1.0 : -1.0;
  return axis;
}

}  // namespace humanfit
