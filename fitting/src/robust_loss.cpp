#include "humanfit/fitting/robust_loss.h"

#include <ceres/loss_function.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

constexpr double kLeastPowerExponent = 1.2;    // Zhang 1997 suggests p = 1.2
constexpr double kLeastPowerSmoothing = 1e-3;  // e / c: keeps rho'(0) finite

// 2w (sqrt(s + w^2) - w): the smoothed absolute value (small w) or L1-L2 (w = c).
void evaluateSoftAbsolute(double s, double w, double out[3]) {
  const double root = std::sqrt(s + w * w);
  out[0] = 2.0 * w * (root - w);
  out[1] = w / root;
  out[2] = -0.5 * w / (root * root * root);
}

}  // namespace

const std::vector<std::string>& lossTypeNames() {
  static const std::vector<std::string> names = {"least-squares", "least-absolute", "l1-l2",  "least-power",
                                                 "fair",          "huber",          "cauchy", "geman-mcclure",
                                                 "welsch",        "tukey"};
  return names;
}

std::string lossTypeName(LossType type) { return lossTypeNames().at(static_cast<int>(type)); }

LossType parseLossType(const std::string& name) {
  std::string normalized = name;
  for (char& c : normalized) c = c == '_' ? '-' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::vector<std::string>& names = lossTypeNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == normalized) return static_cast<LossType>(i);
  }
  std::string valid;
  for (const std::string& known : names) valid += (valid.empty() ? "" : ", ") + known;
  throw Error("unknown robust loss '" + name + "'; valid names: " + valid);
}

double tuningConstant(LossType type) {
  switch (type) {
    case LossType::LeastSquares:
      return 1.0;
    case LossType::LeastAbsolute:
      return 0.01;
    case LossType::L1L2:
      return 1.2871;
    case LossType::LeastPower:
      return 1.0;
    case LossType::Fair:
      return 1.3998;
    case LossType::Huber:
      return 1.345;
    case LossType::Cauchy:
      return 2.3849;
    case LossType::GemanMcClure:
      return 3.7874;
    case LossType::Welsch:
      return 2.9846;
    case LossType::Tukey:
      return 4.6851;
  }
  throw Error("tuningConstant: invalid loss type");
}

RobustLoss::RobustLoss(LossType type, double scale) : type_(type), scale_(scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw Error("robust loss '" + lossTypeName(type) + "': the scale must be positive and finite, got " +
                std::to_string(scale));
  }
}

void RobustLoss::evaluateSquared(double s, double out[3]) const {
  const double c = scale_;
  const double b = c * c;
  switch (type_) {
    case LossType::LeastSquares:
      out[0] = s, out[1] = 1.0, out[2] = 0.0;
      return;
    case LossType::LeastAbsolute:
    case LossType::L1L2:
      evaluateSoftAbsolute(s, c, out);
      return;
    case LossType::LeastPower: {
      const double p = kLeastPowerExponent;
      const double t = (s + kLeastPowerSmoothing * kLeastPowerSmoothing * b) / b;
      const double t0 = kLeastPowerSmoothing * kLeastPowerSmoothing;
      out[0] = (2.0 / p) * b * (std::pow(t, 0.5 * p) - std::pow(t0, 0.5 * p));
      out[1] = std::pow(t, 0.5 * p - 1.0);
      out[2] = (0.5 * p - 1.0) * std::pow(t, 0.5 * p - 2.0) / b;
      return;
    }
    case LossType::Fair: {
      // rho'' ~ -1/(2 c r) is unbounded at r = 0; s rho'' still tends to 0, which is
      // what Ceres' correction uses, so r is floored.
      const double r = std::max(std::sqrt(s), 1e-12 * c);
      const double u = r / c;
      out[0] = 2.0 * b * (u - std::log1p(u));
      out[1] = 1.0 / (1.0 + u);
      out[2] = -out[1] * out[1] / (2.0 * c * r);
      return;
    }
    case LossType::Huber:
      if (s <= b) {
        out[0] = s, out[1] = 1.0, out[2] = 0.0;
      } else {
        const double r = std::sqrt(s);
        out[0] = 2.0 * c * r - b;
        out[1] = c / r;
        out[2] = -0.5 * out[1] / s;
      }
      return;
    case LossType::Cauchy: {
      const double inverse = 1.0 / (1.0 + s / b);
      out[0] = b * std::log1p(s / b);
      out[1] = inverse;
      out[2] = -inverse * inverse / b;
      return;
    }
    case LossType::GemanMcClure: {
      const double sum = b + s;
      out[0] = s * b / sum;
      out[1] = b * b / (sum * sum);
      out[2] = -2.0 * b * b / (sum * sum * sum);
      return;
    }
    case LossType::Welsch: {
      const double e = std::exp(-s / b);
      out[0] = b * (1.0 - e);
      out[1] = e;
      out[2] = -e / b;
      return;
    }
    case LossType::Tukey:
      if (s <= b) {
        const double t = 1.0 - s / b;
        out[0] = b / 3.0 * (1.0 - t * t * t);
        out[1] = t * t;
        out[2] = -2.0 * t / b;
      } else {
        out[0] = b / 3.0, out[1] = 0.0, out[2] = 0.0;
      }
      return;
  }
  throw Error("RobustLoss: invalid loss type " + std::to_string(static_cast<int>(type_)));
}

double RobustLoss::rho(double r) const {
  double out[3];
  evaluateSquared(r * r, out);
  return out[0];
}

double RobustLoss::psi(double r) const {
  double out[3];
  evaluateSquared(r * r, out);
  return 2.0 * r * out[1];
}

double RobustLoss::weight(double r) const {
  double out[3];
  evaluateSquared(r * r, out);
  return 2.0 * out[1];
}

RobustLoss makeRobustLoss(LossType type, double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw Error("robust loss '" + lossTypeName(type) + "': the noise scale sigma must be positive and finite, got " +
                std::to_string(sigma));
  }
  return RobustLoss(type, tuningConstant(type) * sigma);
}

RobustLoss makeRobustLoss(const std::string& name, double sigma) { return makeRobustLoss(parseLossType(name), sigma); }

namespace {

class CeresRobustLoss : public ceres::LossFunction {
 public:
  explicit CeresRobustLoss(const RobustLoss& loss) : loss_(loss) {}
  void Evaluate(double s, double out[3]) const override { loss_.evaluateSquared(s, out); }

 private:
  RobustLoss loss_;
};

}  // namespace

std::unique_ptr<ceres::LossFunction> makeCeresLoss(const RobustLoss& loss) {
  return std::make_unique<CeresRobustLoss>(loss);
}

double medianAbsoluteDeviationScale(const Eigen::Ref<const Eigen::VectorXd>& residuals) {
  std::vector<double> scratch;
  return medianAbsoluteDeviationScale(residuals, scratch);
}

double medianAbsoluteDeviationScale(const Eigen::Ref<const Eigen::VectorXd>& residuals, std::vector<double>& scratch) {
  if (residuals.size() == 0) return 0.0;
  std::vector<double>& magnitudes = scratch;
  magnitudes.resize(residuals.size());
  for (Eigen::Index i = 0; i < residuals.size(); ++i) magnitudes[i] = std::abs(residuals[i]);
  const std::size_t middle = magnitudes.size() / 2;
  std::nth_element(magnitudes.begin(), magnitudes.begin() + middle, magnitudes.end());
  double median = magnitudes[middle];
  if (magnitudes.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(magnitudes.begin(), magnitudes.begin() + middle));
  }
  return 1.4826 * median;
}

}  // namespace humanfit
