// SPDX-License-Identifier: MIT
// The error model (attitude/uncertainty.hpp) against the closed form integrated
// numerically from the transfer functions, and against a Monte-Carlo run of the real
// filters on synthetic white noise at rest: the spread of the filter's own tilt error is
// what the model has to predict.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "attitude/filter.hpp"
#include "attitude/rotation.hpp"
#include "attitude/uncertainty.hpp"

namespace {

using att::FilterMode;
using att::FilterParams;
using att::kDegPerRad;
using att::kRadPerDeg;
using att::LowPassOrder;
using att::UncertaintyModel;
using att::UncertaintyParams;
using att::Vec3;

constexpr double kPi = std::numbers::pi;

// (1 / 2 pi) Int_{-inf}^{inf} |H(j w)|^2 dw by the midpoint rule on w = tan(u), u in
// (-pi/2, pi/2): independent of the partial-fraction formula the header quotes.
template <class H>
double white_noise_gain(H h) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = -kPi / 2 + (i + 0.5) * kPi / n;
    const double w = std::tan(u);
    const double dw_du = 1.0 + w * w;
    sum += std::norm(h(std::complex<double>(0.0, w))) * dw_du;
  }
  return sum * (kPi / n) / (2.0 * kPi);
}

UncertaintyParams only(double gyro_noise, double bias, double accel_noise) {
  UncertaintyParams p;
  p.gyro_noise_dps_rthz = gyro_noise;
  p.gyro_bias_dps = bias;
  p.accel_noise_g_rthz = accel_noise;
  p.gyro_scale_error = 0.0;
  return p;
}

// GIVEN each noise source alone WHEN the steady tilt variance is asked THEN it is the
// variance of that white noise through the filter's error transfer function.
TEST(UncertaintyClosedForm, EachTermIsTheNoiseThroughTheErrorTransferFunction) {
  const double tau = 1.7, w = 1.0 / tau, r = std::numbers::sqrt2;
  using C = std::complex<double>;
  const double ng = 0.3 * kRadPerDeg, na = 0.01;
  // Gyro rate noise -> tilt: (1 - L) / s.
  const double g1 = white_noise_gain([&](C s) { return 1.0 / (s + w); });
  const double g2 =
      white_noise_gain([&](C s) { return (s + r * w) / (s * s + r * w * s + w * w); });
  // Accel tilt noise -> tilt: L.
  const double a1 = white_noise_gain([&](C s) { return w / (s + w); });
  const double a2 = white_noise_gain([&](C s) { return w * w / (s * s + r * w * s + w * w); });
  const UncertaintyParams gyro = only(0.3, 0.0, 0.0), acc = only(0.0, 0.0, 0.01);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(gyro, LowPassOrder::first, tau), ng * ng * g1,
              1e-4 * ng * ng * g1);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(gyro, LowPassOrder::butterworth2, tau), ng * ng * g2,
              1e-4 * ng * ng * g2);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(acc, LowPassOrder::first, tau), na * na * a1,
              1e-4 * na * na * a1);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(acc, LowPassOrder::butterworth2, tau), na * na * a2,
              1e-4 * na * na * a2);
  // A constant bias b: the DC gain of (1 - L) / s, i.e. the low-pass's lag of a ramp.
  const double b = 0.1 * kRadPerDeg;
  const UncertaintyParams bias = only(0.0, 0.1, 0.0);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(bias, LowPassOrder::first, tau), tau * tau * b * b,
              1e-12);
  EXPECT_NEAR(att::steady_tilt_variance_rad2(bias, LowPassOrder::butterworth2, tau),
              2.0 * tau * tau * b * b, 1e-12);
}

// Monte-Carlo: the filter at rest, level, on white noise of the given densities (per
// sample: density / sqrt(dt)), bias and motion-bias estimation off so that only the
// modelled sources act. Returns the mean square of the roll and pitch errors after the
// filter settled, rad^2, and their mean (roll, pitch), rad.
struct TiltErrorStats {
  double mean_sq = 0.0;
  double mean_roll = 0.0;
};
TiltErrorStats simulate(FilterMode mode, double tau, double ng_dps, double na_g,
                        const Vec3& bias_dps, unsigned seed) {
  FilterParams p;
  p.mode = mode;
  p.tau_s = tau;
  p.rest_bias = false;
  p.motion_bias_tau_s = 0.0;
  p.accel_reject_g = 10.0;
  att::Filter filter(p);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double dt = 0.005;
  const int steps = static_cast<int>(400.0 / dt), settle = static_cast<int>(15.0 * tau / dt);
  double sum_sq = 0.0, sum_roll = 0.0;
  int n = 0;
  for (int i = 0; i < steps; ++i) {
    att::ImuSample s;
    s.t_s = i * dt;
    s.accel_g = Vec3(0.0, 0.0, -1.0) + na_g / std::sqrt(dt) * Vec3(gauss(rng), gauss(rng), 0.0);
    s.gyro_dps = bias_dps + ng_dps / std::sqrt(dt) * Vec3(gauss(rng), gauss(rng), gauss(rng));
    const att::FilterOutput o = filter.update(s);
    if (i < settle) continue;
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    att::euler_zyx_rad(o.q_nb, &roll, &pitch, &yaw);
    sum_sq += roll * roll + pitch * pitch;
    sum_roll += roll;
    n += 2;
  }
  return TiltErrorStats{sum_sq / n, 2.0 * sum_roll / n};
}

double monte_carlo_variance(FilterMode mode, double tau, double ng_dps, double na_g) {
  double v = 0.0;
  const int seeds = 4;
  for (int k = 0; k < seeds; ++k) {
    v += simulate(mode, tau, ng_dps, na_g, Vec3::Zero(), 11u + static_cast<unsigned>(k)).mean_sq;
  }
  return v / seeds;
}

// The closed form holds for the real filters within the Monte-Carlo spread (about 4 %
// for 1600 time constants; 12 % allowed).
TEST(UncertaintyMonteCarlo, GyroNoiseThroughTheComplementaryFilter) {
  const double tau = 1.0, ng = 0.2;
  const double model =
      att::steady_tilt_variance_rad2(only(ng, 0.0, 0.0), LowPassOrder::butterworth2, tau);
  EXPECT_NEAR(monte_carlo_variance(FilterMode::complementary, tau, ng, 0.0) / model, 1.0, 0.12);
}

TEST(UncertaintyMonteCarlo, AccelNoiseThroughTheComplementaryFilter) {
  const double tau = 1.0, na = 0.01;
  const double model =
      att::steady_tilt_variance_rad2(only(0.0, 0.0, na), LowPassOrder::butterworth2, tau);
  EXPECT_NEAR(monte_carlo_variance(FilterMode::complementary, tau, 0.0, na) / model, 1.0, 0.12);
}

TEST(UncertaintyMonteCarlo, BothNoisesThroughThePaperFilter) {
  const double tau = 1.0, ng = 0.2, na = 0.01;
  const double model = att::steady_tilt_variance_rad2(only(ng, 0.0, na), LowPassOrder::first, tau);
  EXPECT_NEAR(monte_carlo_variance(FilterMode::paper, tau, ng, na) / model, 1.0, 0.12);
}

TEST(UncertaintyMonteCarlo, ConstantBiasLeavesTheLowPassLagOfItsRamp) {
  const double tau = 1.0, b = 0.5;  // deg/s on the roll axis
  const double model =
      std::sqrt(att::steady_tilt_variance_rad2(only(0.0, b, 0.0), LowPassOrder::butterworth2, tau));
  const TiltErrorStats st = simulate(FilterMode::complementary, tau, 0.0, 0.0, Vec3(b, 0, 0), 1);
  EXPECT_NEAR(std::abs(st.mean_roll) / model, 1.0, 0.03);
}

// GIVEN the model running WHEN accel corrections are rejected THEN the tilt sigma grows
// like an unreferenced angle, and decays back to the steady state once they resume.
TEST(UncertaintyModelSteps, RejectionGrowsTheTiltSigmaAndResumingDecaysIt) {
  const UncertaintyParams p = only(0.05, 0.02, 0.001);
  UncertaintyModel m(p);
  const double dt = 0.01, tau = 1.5;
  const auto order = LowPassOrder::butterworth2;
  m.update(0.0, tau, order, false);
  for (int i = 0; i < 3000; ++i) m.update(dt, tau, order, false);
  const double steady_deg = std::sqrt(att::steady_tilt_variance_rad2(p, order, tau)) * kDegPerRad;
  EXPECT_NEAR(m.current(tau, order).roll_deg, steady_deg, 1e-6 * steady_deg);
  for (int i = 0; i < 500; ++i) m.update(dt, tau, order, true);  // 5 s rejected
  // Added variance: Ng^2 T + (sb T)^2, the steady part kept.
  const double T = 5.0, ng = 0.05 * kRadPerDeg, sb = 0.02 * kRadPerDeg;
  const double expect_deg =
      std::sqrt(steady_deg * steady_deg * kRadPerDeg * kRadPerDeg + ng * ng * T + sb * sb * T * T) *
      kDegPerRad;
  EXPECT_NEAR(m.current(tau, order).pitch_deg, expect_deg, 0.01 * expect_deg);
  EXPECT_GT(m.current(tau, order).pitch_deg, 1.5 * steady_deg);
  // Resumed for 10 envelope time constants: back within 1 % of the steady state.
  for (int i = 0; i < 2122; ++i) m.update(dt, tau, order, false);
  EXPECT_NEAR(m.current(tau, order).roll_deg, steady_deg, 0.01 * steady_deg);
}

// Without a magnetometer yaw is never referenced: sigma = sqrt(Ng^2 t + (sb t)^2),
// growing without bound.
TEST(UncertaintyModelSteps, YawSigmaIsTheUnreferencedAngleRandomWalkPlusBiasRamp) {
  const UncertaintyParams p = only(0.01, 0.05, 0.001);
  UncertaintyModel m(p);
  m.update(0.0, 1.0, LowPassOrder::butterworth2, false);
  EXPECT_EQ(m.current(1.0, LowPassOrder::butterworth2).yaw_deg, 0.0);
  for (int i = 0; i < 10000; ++i) m.update(0.01, 1.0, LowPassOrder::butterworth2, i % 2 == 0);
  const double t = 100.0;
  const double expect_deg = std::sqrt(0.01 * 0.01 * t + 0.05 * 0.05 * t * t);  // deg
  EXPECT_NEAR(m.current(1.0, LowPassOrder::butterworth2).yaw_deg, expect_deg, 1e-6 * expect_deg);
}

// Referenced by the field through a first-order low-pass with tau: the yaw variance is
// Ng^2 tau / 2 + (tau sb)^2 + sm^2, bounded; once the reference is lost it grows from
// there as the unreferenced angle does.
TEST(UncertaintyModelSteps, AReferencedYawIsBoundedAndDriftsFromThereOnceTheFieldIsLost) {
  UncertaintyParams p = only(0.01, 0.05, 0.001);
  p.mag_heading_deg = 1.5;
  UncertaintyModel m(p);
  const double tau = 12.0;
  m.update(0.0, 1.0, LowPassOrder::butterworth2, false, 0.0, true, tau);
  for (int i = 0; i < 10000; ++i)
    m.update(0.01, 1.0, LowPassOrder::butterworth2, false, 0.0, true, tau);
  const double ref_var = 0.01 * 0.01 * tau / 2.0 + tau * tau * 0.05 * 0.05 + 1.5 * 1.5;  // deg^2
  EXPECT_NEAR(m.current(1.0, LowPassOrder::butterworth2).yaw_deg, std::sqrt(ref_var), 1e-9);
  for (int i = 0; i < 2000; ++i)
    m.update(0.01, 1.0, LowPassOrder::butterworth2, false, 0.0, false, tau);
  const double t = 20.0;
  const double lost_deg = std::sqrt(ref_var + 0.01 * 0.01 * t + 0.05 * 0.05 * t * t);
  EXPECT_NEAR(m.current(1.0, LowPassOrder::butterworth2).yaw_deg, lost_deg, 1e-6 * lost_deg);
}

// A scale-factor error e acts as a bias e * rate: at a steady rate w the yaw sigma gains
// (e w t)^2 and the tilt sigma the bias term with sb^2 + (e w)^2.
TEST(UncertaintyModelSteps, ScaleErrorActsAsABiasProportionalToTheRate) {
  UncertaintyParams p = only(0.0, 0.0, 0.0);
  p.gyro_scale_error = 0.002;
  UncertaintyModel m(p);
  const double w = 100.0, tau = 1.0;  // deg/s, s
  m.update(0.0, tau, LowPassOrder::butterworth2, false, w);
  for (int i = 0; i < 20000; ++i) m.update(0.005, tau, LowPassOrder::butterworth2, false, w);
  const att::AttitudeStd s = m.current(tau, LowPassOrder::butterworth2);
  EXPECT_NEAR(s.yaw_deg, 0.002 * w * 100.0, 1e-3);
  EXPECT_NEAR(s.roll_deg, std::numbers::sqrt2 * tau * 0.002 * w, 1e-3);
}

// The first step reports the single-sample accel tilt noise, Na / sqrt(dt).
TEST(UncertaintyModelSteps, StartsFromOneAccelSample) {
  const UncertaintyParams p = only(0.005, 0.0, 0.002);
  UncertaintyModel m(p);
  m.update(0.0, 1.0, LowPassOrder::butterworth2, false);
  const double dt = 0.005;
  const att::AttitudeStd s = m.update(dt, 1.0, LowPassOrder::butterworth2, false);
  const double single_deg = 0.002 / std::sqrt(dt) * kDegPerRad;
  EXPECT_NEAR(s.roll_deg, single_deg, 0.01 * single_deg);
}

}  // namespace
