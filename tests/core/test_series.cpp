// SPDX-License-Identifier: MIT
// The truncated series of series.hpp against libm over the whole range each is used on,
// and the functions built on them against closed forms. The allowed error is the series'
// own truncation bound (its first omitted term, derived here from the Taylor
// coefficients, not taken from the header) plus the rounding of a few double operations
// (4 ulp of the result, which is near 1 on every range).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>

#include "attitude/rotation.hpp"
#include "attitude/series.hpp"

namespace {

namespace series = att::series;
constexpr double kUlp = std::numeric_limits<double>::epsilon();
constexpr double kRounding = 4.0 * kUlp;
constexpr int kPoints = 20001;

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

// Worst |series - libm| - bound over kPoints evenly spaced arguments in [0, max], and the
// worst error itself.
template <class Series, class Libm, class Bound>
void sweep(double max, Series f, Libm ref, Bound bound, double* worst_excess, double* worst) {
  *worst_excess = -1.0;
  *worst = 0.0;
  for (int i = 0; i < kPoints; ++i) {
    const double x = max * i / (kPoints - 1);
    const double e = std::abs(f(x) - ref(x));
    *worst = std::max(*worst, e);
    *worst_excess = std::max(*worst_excess, e - bound(x));
  }
}

TEST(Series, ExpNegWithinItsTruncationBoundOfLibmOverZeroTo0p02) {
  double excess = 0.0, worst = 0.0;
  sweep(
      series::kExpNegMax, series::exp_neg, [](double x) { return std::exp(-x); },
      [](double x) { return std::pow(x, 7) / factorial(7) + kRounding; }, &excess, &worst);
  EXPECT_LE(excess, 0.0) << "largest error " << worst;
  // The range covers 2 dt / (sqrt(2) tau) for dt up to 24 ms at the default tau of 1.75 s.
  EXPECT_GE(series::kExpNegMax, 2.0 * 0.024 / (std::sqrt(2.0) * 1.75));
}

// Relative to the result: the heading's gains are small numbers.
TEST(Series, OneMinusExpNegWithinItsTruncationBoundOfExpm1RelativeOverZeroTo0p02) {
  double worst = 0.0;
  for (int i = 1; i < kPoints; ++i) {
    const double x = series::kExpNegMax * i / (kPoints - 1);
    const double ref = -std::expm1(-x);
    const double rel = std::abs(series::one_minus_exp_neg(x) - ref) / ref;
    EXPECT_LE(rel, std::pow(x, 7) / factorial(8) + kRounding) << x;
    worst = std::max(worst, rel);
  }
  std::printf("largest relative error %.3g\n", worst);
}

TEST(Series, CosOfAHalfAngleWithinItsTruncationBoundOfLibmUpTo0p05Rad) {
  double excess = 0.0, worst = 0.0;
  const double h_max = std::sqrt(series::kHalfAngleSqMax);
  sweep(
      h_max, [](double h) { return series::cos_h2(h * h); }, [](double h) { return std::cos(h); },
      [](double h) { return std::pow(h, 10) / factorial(10) + kRounding; }, &excess, &worst);
  EXPECT_LE(excess, 0.0) << "largest error " << worst;
}

TEST(Series, SinOverHalfAngleWithinItsTruncationBoundOfLibmUpTo0p05Rad) {
  double excess = 0.0, worst = 0.0;
  const double h_max = std::sqrt(series::kHalfAngleSqMax);
  sweep(
      h_max, [](double h) { return series::sinc_h2(h * h); },
      [](double h) { return h == 0.0 ? 1.0 : std::sin(h) / h; },
      [](double h) { return std::pow(h, 10) / factorial(11) + kRounding; }, &excess, &worst);
  EXPECT_LE(excess, 0.0) << "largest error " << worst;
}

TEST(Series, AtanOverTWithinItsTruncationBoundOfLibmUpTo0p01) {
  double excess = 0.0, worst = 0.0;
  const double t_max = std::sqrt(series::kAtanSqMax);
  sweep(
      t_max, [](double t) { return series::atan_over_t_t2(t * t); },
      [](double t) { return t == 0.0 ? 1.0 : std::atan(t) / t; },
      [](double t) { return std::pow(t, 8) / 9.0 + kRounding; }, &excess, &worst);
  EXPECT_LE(excess, 0.0) << "largest error " << worst;
}

// The exponential map on both sides of the series' range, against Eigen's angle-axis
// quaternion (cos(a/2), sin(a/2) axis).
TEST(Series, RotationVectorQuaternionMatchesAngleAxisBelowAndAboveTheSeriesRange) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (double angle : {0.0, 1e-14, 1e-9, 1e-4, 0.0017, 0.02, 0.0999, 0.1, 0.1001, 0.5, 2.0}) {
    const Eigen::Quaterniond q = att::quat_from_rotation_vector(angle * axis);
    const Eigen::Quaterniond r(Eigen::AngleAxisd(angle, axis));
    EXPECT_NEAR(q.w(), r.w(), kRounding) << angle;
    EXPECT_NEAR(q.x(), r.x(), kRounding) << angle;
    EXPECT_NEAR(q.y(), r.y(), kRounding) << angle;
    EXPECT_NEAR(q.z(), r.z(), kRounding) << angle;
    EXPECT_NEAR(q.norm(), 1.0, kRounding) << angle;
  }
}

}  // namespace
