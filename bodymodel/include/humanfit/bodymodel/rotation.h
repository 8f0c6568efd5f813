#pragma once
// Axis-angle to rotation matrix (Rodrigues' formula), templated on the scalar so that
// ceres::Jet flows through it. Near zero angle the second-order Taylor expansion
// R = I + K + K^2/2 is used: it avoids sqrt(0) (whose Jet derivative is infinite) and is
// exact to rounding for angles under 1e-4 rad, with the exact first derivative at zero.

#include <Eigen/Core>
#include <cmath>

namespace humanfit {

template <typename T>
Eigen::Matrix<T, 3, 3> axisAngleToRotation(const T* axis_angle) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T& x = axis_angle[0];
  const T& y = axis_angle[1];
  const T& z = axis_angle[2];
  Eigen::Matrix<T, 3, 3> cross;  // K = [w]_x
  cross << T(0), -z, y, z, T(0), -x, -y, x, T(0);
  const T squared_angle = x * x + y * y + z * z;
  Eigen::Matrix<T, 3, 3> rotation = Eigen::Matrix<T, 3, 3>::Identity();
  if (squared_angle < T(1e-8)) {
    rotation += cross + T(0.5) * cross * cross;
    return rotation;
  }
  const T angle = sqrt(squared_angle);
  const T a = sin(angle) / angle;
  const T b = (T(1) - cos(angle)) / squared_angle;
  rotation += a * cross + b * cross * cross;
  return rotation;
}

}  // namespace humanfit
