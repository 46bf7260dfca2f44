// SPDX-License-Identifier: MIT
// The pipeline tells its error model when the accel correction is held: after T s of
// specific force beyond accel_reject_g the published tilt sigma is the closed form of
// uncertainty.hpp, worked out here by hand from the default UncertaintyParams and tau.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "attitude/flags.hpp"
#include "attitude/pipeline.hpp"

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

att::ImuSample level_sample(double t_s, double accel_down_g) {
  att::ImuSample s;
  s.t_s = t_s;
  s.accel_g = att::Vec3(0.0, 0.0, accel_down_g);  // body FRD, z down: level reads -1 g
  s.temp_c = 25.0;
  return s;
}

}  // namespace

TEST(PipelineUncertainty, AfterTSecondsOfRejectedAccelTheTiltSigmaIsTheClosedForm) {
  att::PipelineParams p;  // default uncertainty and filter: complementary, tau 1.75 s
  std::string error;
  p.mounting = att::Mounting::from_name("none", &error).value();
  p.filter.rest_bias = false;  // nothing moves the (zero) body rate
  p.filter.motion_bias_tau_s = 0.0;
  att::Pipeline pipe(p);
  const double dt = 0.01, tau = 1.75;
  double t = 0.0;
  // 30 s level: the start's excess (Na^2 / dt) decays with exp(-2 t / (sqrt 2 tau)), to
  // e^-24 of 1.6e-3 rad^2: nothing left.
  for (int i = 0; i < 3000; ++i, t += dt) {
    const att::PipelineOutput o = pipe.step(level_sample(t, -1.0));
    ASSERT_FALSE(o.flags & att::kFlagAccelRejected);
  }
  // Butterworth (complementary mode) steady state, rad^2, from uncertainty.hpp:
  //   Ng^2 3 tau / (2 r) + Na^2 / (2 r tau) + 2 tau^2 sb^2, r = sqrt 2,
  // Ng = 0.005 deg/sqrt(s), Na = 0.004 g/sqrt(Hz), sb = 0.15 deg/s; the scale error adds
  // nothing at zero rate.
  const double r = std::numbers::sqrt2, ng = 0.005 * kRadPerDeg, na = 0.004;
  const double sb = 0.15 * kRadPerDeg;
  const double steady =
      ng * ng * 3.0 * tau / (2.0 * r) + na * na / (2.0 * r * tau) + 2.0 * tau * tau * sb * sb;
  const double steady_deg = std::sqrt(steady) / kRadPerDeg;  // 0.385 deg
  const att::PipelineOutput before = pipe.step(level_sample(t, -1.0));
  t += dt;
  EXPECT_NEAR(before.std.roll_deg, steady_deg, 1e-3 * steady_deg);
  // T = 4 s of 2.5 g along z (| |a| - 1 g | = 1.5 g > accel_reject_g = 1 g): the tilt
  // is unreferenced, its variance grows by Ng^2 T + (sb T)^2 (the bias ramp).
  const int n = 400;
  att::PipelineOutput o;
  for (int i = 0; i < n; ++i, t += dt) {
    o = pipe.step(level_sample(t, -2.5));
    ASSERT_TRUE(o.flags & att::kFlagAccelRejected) << i;
  }
  const double T = n * dt;
  const double expect_deg = std::sqrt(steady + ng * ng * T + sb * sb * T * T) / kRadPerDeg;
  // 0.713 deg; the model's sum over steps is sb^2 T (T + dt): 0.25 % above (sb T)^2.
  EXPECT_NEAR(o.std.roll_deg, expect_deg, 0.01 * expect_deg);
  EXPECT_NEAR(o.std.pitch_deg, expect_deg, 0.01 * expect_deg);
}
