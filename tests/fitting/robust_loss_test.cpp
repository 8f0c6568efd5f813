// The loss zoo: derivatives against finite differences, every loss against its textbook
// formula, the Ceres adapter, names, and robust line/plane fits with 30% gross outliers.
#include <ceres/loss_function.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "humanfit/core/error.h"
#include "humanfit/fitting/irls.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

std::vector<LossType> allLossTypes() {
  std::vector<LossType> types;
  for (const std::string& name : lossTypeNames()) types.push_back(parseLossType(name));
  return types;
}

// Squared residuals at which the losses are checked: both sides of every loss's scale,
// away from the kinks of Huber (s = c^2) and Tukey (s = c^2).
const std::vector<double> kSquaredResiduals = {1e-4, 0.04, 0.3, 0.81, 1.44, 2.7, 6.0, 20.0};

TEST(RobustLossTest, CeresFormDerivativesMatchFiniteDifferences) {
  for (LossType type : allLossTypes()) {
    const RobustLoss loss(type, 1.1);
    for (double s : kSquaredResiduals) {
      if (std::abs(s - 1.21) < 0.05) continue;
      const double h = 1e-6 * std::max(s, 1e-2);
      double at[3], plus[3], minus[3];
      loss.evaluateSquared(s, at);
      loss.evaluateSquared(s + h, plus);
      loss.evaluateSquared(s - h, minus);
      SCOPED_TRACE(lossTypeName(type) + " s=" + std::to_string(s));
      EXPECT_NEAR(at[1], (plus[0] - minus[0]) / (2 * h), 1e-6 * std::max(1.0, std::abs(at[1])));
      EXPECT_NEAR(at[2], (plus[1] - minus[1]) / (2 * h), 1e-5 * std::max(1.0, std::abs(at[2])));
    }
  }
}

TEST(RobustLossTest, PsiIsTheDerivativeOfRho) {
  for (LossType type : allLossTypes()) {
    const RobustLoss loss(type, 0.7);
    for (double s : kSquaredResiduals) {
      for (double r : {std::sqrt(s), -std::sqrt(s)}) {
        if (std::abs(std::abs(r) - 0.7) < 0.02) continue;
        SCOPED_TRACE(lossTypeName(type) + " r=" + std::to_string(r));
        const double h = 1e-6;
        EXPECT_NEAR(loss.psi(r), (loss.rho(r + h) - loss.rho(r - h)) / (2 * h),
                    1e-6 * std::max(1.0, std::abs(loss.psi(r))));
      }
    }
  }
}

// The textbook M-estimators of Zhang 1997 ("Parameter estimation techniques", table 1),
// written here independently of robust_loss.cpp, with x the residual and c the scale:
// rho(x), psi(x) = rho'(x) and the IRLS weight w(x) = psi(x) / x. Least squares there is
// x^2 / 2, so the library's rho, psi and weight are twice these (robust_loss.h).
struct Textbook {
  double rho, psi, weight;
};

Textbook textbookHuber(double x, double c) {
  if (std::abs(x) <= c) return {x * x / 2, x, 1.0};
  const double sign = x < 0 ? -1.0 : 1.0;
  return {c * (std::abs(x) - c / 2), c * sign, c / std::abs(x)};
}
Textbook textbookCauchy(double x, double c) {
  const double q = 1 + (x / c) * (x / c);
  return {c * c / 2 * std::log(q), x / q, 1 / q};
}
Textbook textbookFair(double x, double c) {
  const double a = std::abs(x) / c;
  return {c * c * (a - std::log(1 + a)), x / (1 + a), 1 / (1 + a)};
}
Textbook textbookWelsch(double x, double c) {
  const double e = std::exp(-(x / c) * (x / c));
  return {c * c / 2 * (1 - e), x * e, e};
}
Textbook textbookTukey(double x, double c) {
  if (std::abs(x) > c) return {c * c / 6, 0.0, 0.0};
  const double t = 1 - (x / c) * (x / c);
  return {c * c / 6 * (1 - t * t * t), x * t * t, t * t};
}
// Zhang's Geman-McClure (x^2/2) / (1 + x^2), at scale c: c^2 rho(x / c).
Textbook textbookGemanMcClure(double x, double c) {
  const double q = 1 + (x / c) * (x / c);
  return {x * x / 2 / q, x / (q * q), 1 / (q * q)};
}
// Zhang's L1-L2 2 (sqrt(1 + x^2/2) - 1), which has no scale.
Textbook textbookL1L2(double x) {
  const double root = std::sqrt(1 + x * x / 2);
  return {2 * (root - 1), x / root, 1 / root};
}
// Zhang's least power |x|^nu / nu with nu = 1.2.
Textbook textbookLeastPower(double x) {
  const double nu = 1.2;
  return {std::pow(std::abs(x), nu) / nu, (x < 0 ? -1.0 : 1.0) * std::pow(std::abs(x), nu - 1),
          std::pow(std::abs(x), nu - 2)};
}

void expectTwiceTheTextbook(const RobustLoss& loss, double x, const Textbook& expected, double tolerance) {
  SCOPED_TRACE(lossTypeName(loss.type()) + " x=" + std::to_string(x));
  EXPECT_NEAR(loss.rho(x), 2 * expected.rho, tolerance * std::max(1.0, 2 * expected.rho));
  EXPECT_NEAR(loss.psi(x), 2 * expected.psi, tolerance * std::max(1.0, 2 * std::abs(expected.psi)));
  EXPECT_NEAR(loss.weight(x), 2 * expected.weight, tolerance * std::max(1.0, 2 * expected.weight));
  double ceres_form[3];
  loss.evaluateSquared(x * x, ceres_form);
  EXPECT_NEAR(ceres_form[0], 2 * expected.rho, tolerance * std::max(1.0, 2 * expected.rho));
  EXPECT_NEAR(ceres_form[1], expected.weight, tolerance * std::max(1.0, expected.weight));
}

TEST(RobustLossTest, MatchesTheTextbookFormulasWithTheLiteratureTuningConstants) {
  // makeRobustLoss(type, sigma) sets c = k sigma with k the 95%-efficiency constant of
  // Zhang 1997 and Holland and Welsch 1977.
  const double sigma = 0.8;
  struct Case {
    LossType type;
    double k;
    Textbook (*formula)(double, double);
  };
  const std::vector<Case> cases = {{LossType::Huber, 1.345, textbookHuber},
                                   {LossType::Cauchy, 2.3849, textbookCauchy},
                                   {LossType::Fair, 1.3998, textbookFair},
                                   {LossType::Welsch, 2.9846, textbookWelsch},
                                   {LossType::Tukey, 4.6851, textbookTukey}};
  for (const Case& test : cases) {
    const RobustLoss loss = makeRobustLoss(test.type, sigma);
    const double c = test.k * sigma;
    EXPECT_NEAR(loss.scale(), c, 1e-12) << lossTypeName(test.type);
    // Residuals on both sides of c (and beyond Tukey's and Huber's kink), of both signs.
    for (double ratio : {0.05, 0.4, 0.9, 1.3, 2.5, 6.0}) {
      for (double x : {ratio * c, -ratio * c}) expectTwiceTheTextbook(loss, x, test.formula(x, c), 1e-12);
    }
  }
  for (double c : {0.5, 3.0}) {
    const RobustLoss loss(LossType::GemanMcClure, c);
    for (double x : {0.1, -0.7, 1.5, 4.0, -9.0}) expectTwiceTheTextbook(loss, x, textbookGemanMcClure(x, c), 1e-12);
  }
  // Zhang's unscaled L1-L2 is the library's at c = sqrt(2).
  const RobustLoss l1l2(LossType::L1L2, std::sqrt(2.0));
  for (double x : {0.1, -0.7, 1.5, 4.0, -30.0}) expectTwiceTheTextbook(l1l2, x, textbookL1L2(x), 1e-12);
  // Least power at c = 1 is smoothed by e = 1e-3 at 0: rho is offset by (2/p) e^p ~ 4e-4,
  // psi and the weight are off by a relative (1 - p/2) e^2 / x^2 < 5e-6 at |x| >= 0.3.
  const RobustLoss least_power(LossType::LeastPower, 1.0);
  for (double x : {0.3, -0.7, 1.5, 4.0, -30.0}) {
    const Textbook expected = textbookLeastPower(x);
    SCOPED_TRACE("least-power x=" + std::to_string(x));
    EXPECT_NEAR(least_power.rho(x), 2 * expected.rho, 5e-4);
    EXPECT_NEAR(least_power.psi(x), 2 * expected.psi, 1e-5 * std::abs(2 * expected.psi));
    EXPECT_NEAR(least_power.weight(x), 2 * expected.weight, 1e-5 * 2 * expected.weight);
  }
  // Least absolute |x|, smoothed at width w = 0.01 sigma and scaled by w so that rho'(0) = 1
  // (Ceres' convention): 2 w |x| - 2 w^2 < rho < 2 w |x|, and the weight w / |x| is off
  // by a relative w^2 / (2 x^2) < 5e-5 at |x| >= 100 w.
  const RobustLoss least_absolute = makeRobustLoss(LossType::LeastAbsolute, 1.0);
  const double w = 0.01;
  EXPECT_NEAR(least_absolute.scale(), w, 1e-15);
  for (double x : {1.0, -7.0, 30.0}) {
    SCOPED_TRACE("least-absolute x=" + std::to_string(x));
    EXPECT_LT(least_absolute.rho(x), 2 * w * std::abs(x));
    EXPECT_GT(least_absolute.rho(x), 2 * w * std::abs(x) - 2 * w * w);
    EXPECT_NEAR(least_absolute.weight(x), 2 * w / std::abs(x), 5e-5 * 2 * w / std::abs(x));
  }
}

TEST(RobustLossTest, CeresConventionNearZero) {
  // rho(0) = 0 and rho'(0) = 1 (the least-squares slope) for every loss (least absolute
  // thanks to its smoothing) but least power, whose weight |r|^(p-2) is unbounded at 0
  // (smoothed to 1000^0.8 there) and which has rho'(c^2) = 1 instead.
  for (LossType type : allLossTypes()) {
    const RobustLoss loss(type, 2.0);
    double out[3];
    loss.evaluateSquared(0.0, out);
    SCOPED_TRACE(lossTypeName(type));
    EXPECT_NEAR(out[0], 0.0, 1e-12);
    if (type == LossType::LeastPower) {
      EXPECT_NEAR(out[1], std::pow(1e3, 0.8), 1e-9 * out[1]);
      loss.evaluateSquared(4.0, out);
      EXPECT_NEAR(out[1], 1.0, 1e-5);
    } else {
      EXPECT_NEAR(out[1], 1.0, 1e-9);
    }
  }
}

TEST(RobustLossTest, KnownValuesAndRedescendingWeights) {
  const RobustLoss huber(LossType::Huber, 1.0);
  EXPECT_DOUBLE_EQ(huber.rho(3.0), 2.0 * 3.0 - 1.0);
  EXPECT_DOUBLE_EQ(huber.weight(4.0), 2.0 * 0.25);
  const RobustLoss cauchy(LossType::Cauchy, 2.0);
  EXPECT_DOUBLE_EQ(cauchy.rho(2.0), 4.0 * std::log(2.0));
  const RobustLoss tukey(LossType::Tukey, 1.5);
  EXPECT_EQ(tukey.weight(1.6), 0.0);
  EXPECT_DOUBLE_EQ(tukey.rho(10.0), 1.5 * 1.5 / 3.0);
  const RobustLoss welsch(LossType::Welsch, 1.0);
  EXPECT_NEAR(welsch.weight(3.0), 2.0 * std::exp(-9.0), 1e-15);
  // Bounded influence: psi of Huber and L1-L2 saturates, of redescenders goes to zero.
  EXPECT_NEAR(RobustLoss(LossType::L1L2, 1.0).psi(1e6), 2.0, 1e-5);
  EXPECT_LT(RobustLoss(LossType::GemanMcClure, 1.0).psi(1e3), 1e-5);
}

TEST(RobustLossTest, CeresAdapterUsesTheSameFormulas) {
  for (LossType type : allLossTypes()) {
    const RobustLoss loss = makeRobustLoss(type, 0.3);
    const std::unique_ptr<ceres::LossFunction> ceres_loss = makeCeresLoss(loss);
    for (double s : kSquaredResiduals) {
      double expected[3], actual[3];
      loss.evaluateSquared(s, expected);
      ceres_loss->Evaluate(s, actual);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(actual[i], expected[i]);
    }
  }
  // Ceres' own Cauchy and Huber losses agree with ours.
  double ours[3], theirs[3];
  RobustLoss(LossType::Cauchy, 0.5).evaluateSquared(0.8, ours);
  ceres::CauchyLoss(0.5).Evaluate(0.8, theirs);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-14);
  RobustLoss(LossType::Huber, 0.5).evaluateSquared(0.8, ours);
  ceres::HuberLoss(0.5).Evaluate(0.8, theirs);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-14);
}

TEST(RobustLossTest, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (LossType type : allLossTypes()) EXPECT_EQ(parseLossType(lossTypeName(type)), type);
  EXPECT_EQ(parseLossType("Geman_McClure"), LossType::GemanMcClure);
  EXPECT_EQ(makeRobustLoss("tukey", 2.0).scale(), 4.6851 * 2.0);
  try {
    parseLossType("bisquare");
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("'bisquare'"));
    EXPECT_THAT(error.what(), HasSubstr("least-squares, least-absolute, l1-l2, least-power, fair, huber, cauchy, "
                                        "geman-mcclure, welsch, tukey"));
  }
  EXPECT_THROW(makeRobustLoss("cauchy", 0.0), Error);
  EXPECT_THROW(RobustLoss(LossType::Huber, std::nan("")), Error);
}

TEST(RobustLossTest, MedianAbsoluteDeviationOfGaussianNoiseIsItsSigma) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.25);
  Eigen::VectorXd residuals(20000);
  for (Eigen::Index i = 0; i < residuals.size(); ++i) residuals[i] = noise(random);
  EXPECT_NEAR(medianAbsoluteDeviationScale(residuals), 0.25, 0.01);
  EXPECT_DOUBLE_EQ(medianAbsoluteDeviationScale(Eigen::Vector4d(1, -2, 3, -4)), 1.4826 * 2.5);
}

// y = 0.7 x - 0.3 with noise 0.01 on x in [0, 1]; 30% of the points replaced by gross
// outliers, uniform in y in [2, 6].
struct LineData {
  Eigen::VectorXd x, y;
};
LineData lineWithOutliers() {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const int n = 400;
  LineData data{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    data.x[i] = unit(random);
    data.y[i] = i % 10 < 3 ? 2.0 + 4.0 * unit(random) : 0.7 * data.x[i] - 0.3 + noise(random);
  }
  return data;
}

TEST(IrlsTest, RobustLineFitRecoversTheLineWithThirtyPercentOutliers) {
  const LineData data = lineWithOutliers();
  IrlsOptions least_squares;
  least_squares.loss = LossType::LeastSquares;
  const LineIrlsResult plain = fitLineIrls(data.x, data.y, least_squares);
  EXPECT_GT(std::abs(plain.intercept + 0.3), 0.5);  // least squares is pulled far off
  for (LossType type : {LossType::Cauchy, LossType::GemanMcClure, LossType::Welsch, LossType::Tukey}) {
    IrlsOptions options;
    options.loss = type;
    const LineIrlsResult robust = fitLineIrls(data.x, data.y, options);
    SCOPED_TRACE(lossTypeName(type));
    EXPECT_NEAR(robust.slope, 0.7, 0.01);
    EXPECT_NEAR(robust.intercept, -0.3, 0.005);
    // The MAD over all residuals, outliers included, overestimates sigma by about 60%
    // at 30% contamination (the median is the inliers' 71st percentile).
    EXPECT_GT(robust.sigma, 0.01);
    EXPECT_LT(robust.sigma, 0.02);
    // The outliers end with (near) zero weight, the inliers with (near) full weight.
    EXPECT_LT(robust.weights[0] / robust.weights[5], 1e-3);
  }
}

TEST(IrlsTest, RobustPlaneFitRecoversThePlaneWithThirtyPercentOutliers) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  const Eigen::Vector3d normal = Eigen::Vector3d(1.0, 2.0, 2.0).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  const Eigen::Vector3d origin(10.0, -4.0, 3.0);  // far from the origin on purpose
  Points points(500, 3);
  for (int i = 0; i < points.rows(); ++i) {
    if (i % 10 < 3) {
      points.row(i) = (origin + Eigen::Vector3d(unit(random), unit(random), unit(random)) * 1.0 +
                       normal * (0.5 + 0.5 * unit(random)))
                          .transpose();
    } else {
      points.row(i) = (origin + u * unit(random) + v * unit(random) + normal * noise(random)).transpose();
    }
  }
  IrlsOptions least_squares;
  least_squares.loss = LossType::LeastSquares;
  const PlaneIrlsResult plain = fitPlaneIrls(points, least_squares);
  const double plain_angle = std::acos(std::min(1.0, std::abs(plain.plane.normal.dot(normal))));
  EXPECT_GT(plain_angle, 0.1);
  for (LossType type : {LossType::Cauchy, LossType::GemanMcClure, LossType::Welsch, LossType::Tukey}) {
    IrlsOptions options;
    options.loss = type;
    const PlaneIrlsResult robust = fitPlaneIrls(points, options);
    SCOPED_TRACE(lossTypeName(type));
    EXPECT_GT(std::abs(robust.plane.normal.dot(normal)), std::cos(0.005));
    EXPECT_NEAR((robust.plane.centroid - origin).dot(normal), 0.0, 0.002);
  }
}

TEST(IrlsTest, RejectsTooFewPoints) {
  EXPECT_THROW(fitLineIrls(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1)), Error);
  EXPECT_THROW(fitLineIrls(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2)), Error);
  EXPECT_THROW(fitPlaneIrls(Points::Zero(2, 3)), Error);
}

}  // namespace
}  // namespace humanfit
