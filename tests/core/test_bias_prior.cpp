// SPDX-License-Identifier: MIT
// The rest-bias estimate gated by its prior (bias_prior.hpp), through the whole chain.
//
// A rotation about gravity leaves the accelerometer unchanged, so a slow level turn
// looks like rest to the detector (gyro steady under rest_gyro_dps, accel steady). Only
// the prior on the bias can tell the two apart: with a tempcal model the residual bias
// is 0 within the model's spread, so a 1.5 deg/s "rest" is ruled out; without one it is
// the datasheet's spread until a first rest, then the estimate's own spread, which grows
// with time (walk_dps_per_sqrt_s) since that rest.
//
// The chip: the seed's drift lines, X (16 degC, 130 mdeg/s) -> (71 degC, -32 mdeg/s) and
// Y (16, 10) -> (76, 1914), and a Z line of our own, plus the datasheet's rate noise
// (0.05 deg/s RMS per sample, PS-MPU-6000A-00 table 6.1), at 100 Hz and 30 degC. Mounting
// "none": chip = body, FRD; level, so the accel reads -1 g on z (z points down) and a
// positive z rate turns the yaw positive.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "attitude/bias_prior.hpp"
#include "attitude/flags.hpp"
#include "attitude/pipeline.hpp"
#include "attitude/rotation.hpp"

namespace {

using att::Vec3;

constexpr double kDt_s = 0.01;
constexpr double kTemp_c = 30.0;
constexpr double kNoise_dps = 0.05;

// The chip's drift lines, deg/s at T degC.
double line(double t0, double b0, double t1, double b1, double t) {
  return b0 + (b1 - b0) * (t - t0) / (t1 - t0);
}
Vec3 chip_drift_dps(double t_c) {
  return {line(16, 0.130, 71, -0.032, t_c), line(16, 0.010, 76, 1.914, t_c),
          line(20, -0.20, 70, 0.40, t_c)};
}

// The same lines as a tempcal (an oven calibration that caught them exactly), 0..100 degC.
att::Tempcal line_tempcal() {
  att::Tempcal cal;
  const Vec3 b0 = chip_drift_dps(0.0), b1 = chip_drift_dps(1.0);
  for (int i = 0; i < 3; ++i)
    cal.gyro[static_cast<std::size_t>(i)] = att::AxisTempcal{{b0[i], b1[i] - b0[i]}, 0.0, 100.0};
  return cal;
}

struct Board {
  att::Pipeline pipe;
  std::mt19937 rng{25};
  std::normal_distribution<double> noise{0.0, kNoise_dps};
  int n = 0;
  double yaw_deg = 0.0;  // true yaw
  explicit Board(const att::PipelineParams& p) : pipe(p) {}
  // Level, turning at yaw_rate_dps about down for duration_s; the chip reads the true
  // rate plus its drift plus extra_bias_dps plus noise.
  att::PipelineOutput hold(double yaw_rate_dps, double duration_s,
                           const Vec3& extra_bias_dps = Vec3::Zero()) {
    att::PipelineOutput out;
    const int steps = static_cast<int>(std::lround(duration_s / kDt_s));
    for (int k = 0; k < steps; ++k, ++n) {
      att::ImuSample s;
      s.t_s = n * kDt_s;
      s.temp_c = kTemp_c;
      s.accel_g = Vec3(0.0, 0.0, -1.0);
      const Vec3 rate(0.0, 0.0, n == 0 ? 0.0 : yaw_rate_dps);
      s.gyro_dps = rate + chip_drift_dps(kTemp_c) + extra_bias_dps +
                   Vec3(noise(rng), noise(rng), noise(rng));
      if (n > 0) yaw_deg += yaw_rate_dps * kDt_s;
      out = pipe.step(s);
    }
    return out;
  }
  std::uint64_t rejected() const { return pipe.filter().complementary().state().rest_rejected; }
};

att::PipelineParams params(bool tempcal) {
  att::PipelineParams p;
  p.mounting = *att::Mounting::from_name("none", nullptr);
  if (tempcal) p.tempcal = line_tempcal();
  return p;
}

// GIVEN an oven tempcal, WHEN the board rests 5 s and then turns at 1.5 deg/s about
// gravity for 20 s, THEN the yaw ends within 0.5 deg of 30 deg: the prior puts the
// residual bias at 0 within 3 sqrt(model_dps^2 + noise^2) = 0.62 deg/s, so the "rest"
// is rejected (once) and nothing is learned from it. Learning it (tau 3 s) would cost
// about 1.5 * (20 - 1.5 - 3) = 23 deg.
TEST(BiasPrior, SlowTurnWithATempcalIsNotLearnedAsBias) {
  Board r(params(true));
  r.hold(0.0, 5.0);
  const att::PipelineOutput out = r.hold(1.5, 20.0);
  EXPECT_NEAR(r.yaw_deg, 30.0, 1e-6);
  EXPECT_NEAR(att::euler_deg(out.att.q_nb).yaw_deg, 30.0, 0.5) << out.att.bias_dps.transpose();
  EXPECT_EQ(r.rejected(), 1u);
  EXPECT_FALSE(out.flags & att::kFlagAtRest);
}

// GIVEN no tempcal, WHEN the board rests 5 s (its drift learned from that first rest,
// the prior being the datasheet's +-20 deg/s) and then turns at 1.5 deg/s for 20 s,
// THEN the yaw error stays within what the estimate's spread allows: the estimate can
// move at most gate_sigma sqrt(w^2 t + noise^2) from what the rest left (w the walk), so
// over T the yaw error is at most the integral of that,
//   g (2 / (3 w^2)) ((w^2 T + r)^(3/2) - r^(3/2)),   g = gate_sigma, r = noise^2
// (3.5 deg for T = 20 s), plus what the start rest left of the z drift (its gain at
// least dt / bias_tau_s for 3.5 s: e^(-3.5/3) of it) times 20 s.
TEST(BiasPrior, SlowTurnWithoutATempcalMovesTheBiasNoFasterThanItsSpreadGrows) {
  Board r(params(false));
  r.hold(0.0, 5.0);
  const att::PipelineOutput out = r.hold(1.5, 20.0);
  const att::BiasPriorParams b;
  const double w2 = b.walk_dps_per_sqrt_s * b.walk_dps_per_sqrt_s;
  const double nr = b.noise_dps * b.noise_dps;
  const double spread_deg =
      b.gate_sigma * (2.0 / (3.0 * w2)) * (std::pow(w2 * 20.0 + nr, 1.5) - std::pow(nr, 1.5));
  const double start_deg = std::fabs(chip_drift_dps(kTemp_c).z()) * std::exp(-3.5 / 3.0) * 20.0;
  EXPECT_NEAR(att::euler_deg(out.att.q_nb).yaw_deg, 30.0, spread_deg + start_deg)
      << "bound " << spread_deg << " + " << start_deg << " deg";
  EXPECT_GE(r.rejected(), 1u);
}

// GIVEN an oven tempcal and a unit whose z drift is 0.3 deg/s off it (inside the prior's
// gate of 0.62 deg/s), WHEN the board rests, THEN the residual bias has learned the
// offset bias_tau_s after the rest is detected (rest_time_s): its gain is at least
// dt / bias_tau_s, so at most e^-1 of the offset is left, plus 4 sigma of the estimate's
// noise (an EMA with gain g leaves sqrt(g / (2 - g)) of the rate noise; g at most four
// times dt / bias_tau_s).
TEST(BiasPrior, TrueRestOffTheModelIsLearnedWithinBiasTau) {
  const att::PipelineParams p = params(true);
  Board r(p);
  const att::PipelineOutput out =
      r.hold(0.0, p.filter.rest_time_s + p.filter.bias_tau_s, Vec3(0.0, 0.0, 0.3));
  const double g = 4.0 * kDt_s / p.filter.bias_tau_s;
  const double noise_dps = 4.0 * kNoise_dps * std::sqrt(g / (2.0 - g));
  EXPECT_NEAR(out.att.bias_dps.z(), 0.3, 0.3 * std::exp(-1.0) + noise_dps);
  EXPECT_NEAR(out.att.bias_dps.x(), 0.0, noise_dps);
  EXPECT_TRUE(out.flags & att::kFlagAtRest);
  EXPECT_EQ(r.rejected(), 0u);
}

}  // namespace
