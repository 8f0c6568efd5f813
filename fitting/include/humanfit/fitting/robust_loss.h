#pragma once
// The robust-loss zoo: one definition per M-estimator, used both as IRLS weights and as
// Ceres loss functions.
//
// Every loss is defined once, in Ceres' form on the squared residual s = r^2
// (ceres/loss_function.h): rho(s), rho'(s), rho''(s), with rho(s) ~ s for small s where
// the loss allows it. The residual-space quantities follow from it:
//   rho(r)    = rho_s(r^2)          (twice the textbook rho(r) of Zhang 1997, "Parameter
//                                    estimation techniques", whose least squares is r^2/2)
//   psi(r)    = d rho(r) / dr = 2 r rho_s'(r^2)
//   weight(r) = psi(r) / r    = 2 rho_s'(r^2)
// so the IRLS weight is 2 for least squares and 2 x the textbook weight for every loss
// (a constant factor, which IRLS ignores). Ceres minimises 1/2 sum rho_s(|f|^2), hence the
// same loss gives the same minimiser in both uses.
//
// Each loss has a scale `scale` (c, in the residual's units). makeRobustLoss takes the
// noise standard deviation sigma instead and sets c = tuningConstant(type) * sigma, the
// constant giving 95% asymptotic efficiency on Gaussian noise (Huber 1.345, Cauchy 2.385,
// Welsch 2.985, Tukey 4.685, Fair 1.400, Geman-McClure 3.787, L1-L2 1.287). A robust
// sigma is 1.4826 times the median absolute deviation (medianAbsoluteDeviationScale).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace ceres {
class LossFunction;
}

namespace humanfit {

enum class LossType {
  LeastSquares,   // rho = s
  LeastAbsolute,  // smoothed |r|: 2c (sqrt(s + c^2) - c), c = 0.01 sigma (kink smoothed away)
  L1L2,           // 2c (sqrt(s + c^2) - c): quadratic below c, linear above (Ceres SoftLOne)
  LeastPower,     // |r|^p with p = 1.2, smoothed at 0: (2/p) c^2 ((s + e^2)/c^2)^(p/2), e = 1e-3 c
  Fair,           // 2c^2 (r/c - log(1 + r/c))
  Huber,          // s below c^2, 2 c r - c^2 above
  Cauchy,         // c^2 log(1 + s/c^2)
  GemanMcClure,   // s / (1 + s/c^2)
  Welsch,         // c^2 (1 - exp(-s/c^2))
  Tukey,          // c^2/3 (1 - (1 - s/c^2)^3) below c^2, c^2/3 above
};

// The names accepted by parseLossType, in the order of LossType:
// least-squares, least-absolute, l1-l2, least-power, fair, huber, cauchy, geman-mcclure,
// welsch, tukey.
const std::vector<std::string>& lossTypeNames();
// The name of a loss type (as listed above).
std::string lossTypeName(LossType type);
// Parses a loss name (case-insensitive; '_' is read as '-').
// Throws humanfit::Error naming the unknown name and listing the valid names.
LossType parseLossType(const std::string& name);
// The factor c / sigma giving 95% efficiency on Gaussian noise (see above); 1 for least
// squares and least power, 0.01 for least absolute (its smoothing width).
double tuningConstant(LossType type);

class RobustLoss {
 public:
  // A loss of the given type with scale c = `scale` > 0 (residual units).
  // Throws humanfit::Error if scale is not positive and finite.
  RobustLoss(LossType type, double scale);

  LossType type() const { return type_; }
  double scale() const { return scale_; }

  // Ceres form on s = r^2 >= 0: out[0] = rho(s), out[1] = rho'(s), out[2] = rho''(s).
  void evaluateSquared(double s, double out[3]) const;
  // Residual form (see the header comment): rho(r), psi(r) = d rho / dr, weight = psi(r)/r.
  double rho(double r) const;
  double psi(double r) const;
  double weight(double r) const;

 private:
  LossType type_;
  double scale_;
};

// A loss by name with noise standard deviation sigma > 0: scale = tuningConstant * sigma.
// Throws humanfit::Error on an unknown name (listing the valid ones) or a bad sigma.
RobustLoss makeRobustLoss(const std::string& name, double sigma);
RobustLoss makeRobustLoss(LossType type, double sigma);

// A ceres::LossFunction evaluating loss.evaluateSquared (the same formulas). Pass it to
// ceres::Problem::AddResidualBlock with .release() (the problem takes ownership by default).
std::unique_ptr<ceres::LossFunction> makeCeresLoss(const RobustLoss& loss);

// 1.4826 * median(|r_i|): a robust estimate of the standard deviation of zero-mean
// residuals (Rousseeuw and Leroy 1987). The residuals are copied (partial sort).
// Returns 0 for an empty vector.
double medianAbsoluteDeviationScale(const Eigen::Ref<const Eigen::VectorXd>& residuals);
// The same, with the caller's scratch buffer for the copy (no allocation once its capacity
// suffices; for per-point hot loops).
double medianAbsoluteDeviationScale(const Eigen::Ref<const Eigen::VectorXd>& residuals, std::vector<double>& scratch);

}  // namespace humanfit
