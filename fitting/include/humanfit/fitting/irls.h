#pragma once
// Iteratively reweighted least squares (IRLS) fits of a line and a plane with any loss of
// the zoo (robust_loss.h). Small, dense problems: used to validate the losses and as a
// reference for the per-neighbourhood fits of normal estimation.
//
// Each iteration solves a weighted least-squares problem with weights w_i = weight(r_i)
// of the previous residuals (Holland and Welsch 1977). The noise sigma is either given or
// re-estimated every iteration as 1.4826 MAD of the residuals; the loss scale is
// tuningConstant(loss) * sigma. The start is the least-squares fit.

#include <Eigen/Core>

#include "humanfit/core/mesh.h"
#include "humanfit/fitting/plane_fit.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {

struct IrlsOptions {
  // The loss whose weights are used.
  LossType loss = LossType::Cauchy;
  // Noise standard deviation; 0 re-estimates it from the residuals each iteration (MAD).
  double sigma = 0.0;
  // Stop after this many reweighting steps, or when no parameter moves by more than
  // tolerance (relative to the data's extent).
  int max_iterations = 50;
  double tolerance = 1e-10;
};

// Checks sigma and tolerance finite and >= 0 and max_iterations >= 0; throws
// humanfit::Error naming the field. fitLineIrls and fitPlaneIrls call it.
void validateIrlsOptions(const IrlsOptions& options);

struct LineIrlsResult {
  double slope = 0.0;  // y = slope * x + intercept
  double intercept = 0.0;
  Eigen::VectorXd weights;  // #P final IRLS weights (loss weight, 0 for rejected points)
  double sigma = 0.0;       // final noise scale
  int iterations = 0;       // reweighting steps done
};

// Regression line y = a x + b through (x_i, y_i), residuals r_i = y_i - a x_i - b.
// Inputs: x, y  #P coordinates, #P >= 2, x not all equal.
// Throws humanfit::Error on mismatched sizes or fewer than 2 points.
LineIrlsResult fitLineIrls(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const IrlsOptions& options = {});

struct PlaneIrlsResult {
  PlaneFit plane;           // centroid, unit normal, eigenvalues of the final weighted fit
  Eigen::VectorXd weights;  // #P final weights
  double sigma = 0.0;
  int iterations = 0;
};

// Orthogonal-distance plane fit, residuals r_i = (p_i - centroid) . normal.
// Inputs: points  #P by 3, #P >= 3.
// Throws humanfit::Error on fewer than 3 points.
PlaneIrlsResult fitPlaneIrls(const Points& points, const IrlsOptions& options = {});

}  // namespace humanfit
