#pragma once
// The Geman-McClure loss of the registration's scores (fitScore, the limb search's vertex
// score), bounded to [0, 1): rho(s) = s / (s + sigma^2) on a squared distance s, that is
// robust_loss.h's GemanMcClure with scale sigma divided by sigma^2.

namespace humanfit {

inline double gemanMcClure(double squared_distance, double sigma) {
  return squared_distance / (squared_distance + sigma * sigma);
}

}  // namespace humanfit
