// SPDX-License-Identifier: MIT
#pragma once
// Parameters of the attitude filters, shared by both modes: each mode reads the fields
// it names (paper mode: integration, k, tau_s; the complementary mode all of them;
// dt_max_s is Filter's sample acceptance). Parsed from [filter] straight into this struct.
#include <optional>

#include "attitude/bias_prior.hpp"
#include "attitude/heading.hpp"
#include "attitude/types.hpp"

namespace att {

// paper: the seed's Euler-angle blend (PaperFilter); complementary: the quaternion
// filter with an accel low-pass in the quasi-inertial frame (ComplementaryFilter).
enum class FilterMode { paper, complementary };

// How one gyro sample turns into the rotation increment over dt[n] = t[n] - t[n-1]
// (rates in deg/s, increment in deg = rate * dt). The right rule depends on what a sample
// means:
//  - rectangle: w[n-1] * dt[n]. The rate at the start of the interval held over it
//    (forward Euler); lags a ramp by slope * dt^2 / 2 per step.
//  - trapezoid: (w[n-1] + w[n]) / 2 * dt[n]. Exact when the samples are instantaneous
//    values of a rate that is linear between them.
//  - interval: w[n] * dt[n]. Exact when sample n is the mean rate over (t[n-1], t[n]],
//    i.e. the interval that ends at it. A decimating MEMS gyro delivers this: the
//    MPU-6050 (behind its DLPF) and BROAD's myon IMU output the averaged rate of the
//    interval just finished, so the trapezoid rule lags such data by half a sample.
// Config values "rectangle", "trapezoid", "interval".
enum class Integration { rectangle, trapezoid, interval };

struct FilterParams {
  FilterMode mode = FilterMode::complementary;
  // Gyro increment rule (see Integration), used by both modes: paper mode adds rate * dt
  // to the Euler angles, complementary mode propagates its quaternion with that rate
  // (minus the residual bias). Default interval: the MPU-6050 behind its DLPF, like
  // BROAD's IMU, outputs the mean rate of the interval just finished (docs/performance.md
  // compares the rules on BROAD); trapezoid is the seed paper's rule.
  Integration integration = Integration::interval;
  // Blend gain: either k (per-step, 0 < k < 1, as in the paper) or tau_s, giving
  // K = dt / (tau_s + dt) each step so behaviour does not depend on the loop rate.
  // Exactly one is used: k when set, otherwise tau_s.
  // In complementary mode tau_s is the time constant of the 2nd-order Butterworth low-pass
  // of the accel in the quasi-inertial frame (cutoff 1 / (2 pi tau_s)); a set k is turned
  // into the tau with K = k at the sample's dt. Default tuned on BROAD (docs/performance.md).
  std::optional<double> k;
  double tau_s = 1.75;  // s; accelerometer time constant

  // Acceleration rejection: hold the accel correction while | |a| - 1 g | exceeds this (g).
  // In complementary mode the accel low-pass still sees the sample (skipping only the
  // large ones would bias its mean), so this guards against shocks; 1.0 tuned on BROAD.
  double accel_reject_g = 1.0;

  // Sample acceptance: dt <= 0 or dt > dt_max_s rejects the sample (state kept).
  double dt_max_s = 0.1;

  // Residual gyro bias estimation at rest (complementary mode only).
  bool rest_bias = true;
  double rest_gyro_dps = 2.0;      // rest when |gyro - bias| (low-passed) stays below this, deg/s
  double rest_accel_g = 0.05;      // ... and accel stays within this of its low-pass, g
  double rest_time_s = 1.5;        // ... for at least this long, s
  double bias_tau_s = 3.0;         // time constant of the bias estimate at rest, s
  double bias_max_dps = 5.0;       // clamp on the residual bias estimate, deg/s
  double rest_filter_tau_s = 0.5;  // low-pass of gyro and accel for rest detection, s
  // What the residual bias can be (bias_prior.hpp): rests it rules out are rejected.
  BiasPriorParams bias_prior;

  // Slow residual bias estimation during motion (complementary mode only): the tilt
  // correction rate, mapped back to the body, is integrated with this time constant.
  // Only the two axes that are horizontal at the time are observable. <= 0 disables it.
  double motion_bias_tau_s = 300.0;  // s

  // The magnetometer's heading step (HeadingCorrection), both modes; used only when
  // field samples are fed (Filter::update_mag).
  HeadingParams heading;
};

// The rate (deg/s) that, times dt[n], is the gyro increment of step n under `rule`, from
// the previous and the current gyro sample (deg/s).
inline Vec3 increment_rate(Integration rule, const Vec3& prev_dps, const Vec3& cur_dps) {
  switch (rule) {
    case Integration::rectangle: return prev_dps;
    case Integration::interval: return cur_dps;
    case Integration::trapezoid: break;
  }
  return 0.5 * (prev_dps + cur_dps);
}

}  // namespace att
