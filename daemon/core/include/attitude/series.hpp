// SPDX-License-Identifier: MIT
#pragma once
// Truncated Taylor series for the small arguments the estimator's per-step functions see
// (a gyro step turns by a fraction of a radian, an accel step's correction by far less,
// and dt is a small fraction of every time constant). Each says the range it is used on
// and the bound of its truncation error there (the first omitted term bounds it: the
// series alternate with terms falling in magnitude); callers fall back to libm outside.
// tests/core/test_series.cpp checks each against libm over its range.
namespace att::series {

// exp(-x) for 0 <= x <= kExpNegMax: the terms to x^6, error <= x^7 / 7! <= 2.6e-16.
inline constexpr double kExpNegMax = 0.02;
inline double exp_neg(double x) {
  return 1.0 -
         x * (1.0 -
              x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0 * (1.0 - x / 6.0)))));
}

// 1 - exp(-x) = -expm1(-x) for 0 <= x <= kExpNegMax, to a relative error: x times the
// terms to x^6 of (1 - exp(-x)) / x, relative error <= x^7 / 8! <= 3.2e-17.
inline double one_minus_exp_neg(double x) {
  return x *
         (1.0 -
          x / 2.0 *
              (1.0 -
               x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0 * (1.0 - x / 6.0 * (1.0 - x / 7.0))))));
}

// cos(h) and sin(h) / h from h2 = h^2, for h2 <= kHalfAngleSqMax (|h| <= 0.05 rad): the
// terms to h^8, errors <= h^10 / 10! <= 2.7e-20 and h^10 / 11! <= 2.5e-21.
inline constexpr double kHalfAngleSqMax = 0.0025;
inline double cos_h2(double h2) {
  return 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)));
}
inline double sinc_h2(double h2) {
  return 1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0 * (1.0 - h2 / 72.0)));
}

// atan(t) / t from t2 = t^2, for t2 <= kAtanSqMax (|t| <= 0.01): the terms to t^6, error
// <= t^8 / 9 <= 1.2e-17.
inline constexpr double kAtanSqMax = 1e-4;
inline double atan_over_t_t2(double t2) {
  return 1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 / 7.0));
}

}  // namespace att::series
