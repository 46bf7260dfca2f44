// SPDX-License-Identifier: MIT
// The error model's steps; see uncertainty.hpp for the derivation.
#include "attitude/uncertainty.hpp"

#include <cmath>
#include <numbers>

#include "attitude/series.hpp"
#include "attitude/units.hpp"

namespace att {
namespace {

constexpr double kSqrt2 = std::numbers::sqrt2;

// Time constant of the low-pass's envelope: the real part of its poles is -1 / this.
double envelope_tau_s(LowPassOrder order, double tau_s) {
  return order == LowPassOrder::first ? tau_s : kSqrt2 * tau_s;
}

// Variance of the effective residual bias, (rad/s)^2: bias plus scale error times rate.
double bias_variance_rad2_s2(const UncertaintyParams& p, double rate_ms_dps2) {
  const double e = p.gyro_scale_error;
  return (p.gyro_bias_dps * p.gyro_bias_dps + e * e * rate_ms_dps2) * kRadPerDeg * kRadPerDeg;
}

}  // namespace

double steady_tilt_variance_rad2(const UncertaintyParams& p, LowPassOrder order, double tau_s,
                                 double rate_ms_dps2) {
  const double ng = p.gyro_noise_dps_rthz * kRadPerDeg;                 // rad/sqrt(s)
  const double sb = std::sqrt(bias_variance_rad2_s2(p, rate_ms_dps2));  // rad/s
  const double na = p.accel_noise_g_rthz;  // rad/sqrt(Hz) of tilt per g
  if (order == LowPassOrder::first) {
    return ng * ng * tau_s / 2.0 + na * na / (2.0 * tau_s) + tau_s * tau_s * sb * sb;
  }
  return ng * ng * 3.0 * tau_s / (2.0 * kSqrt2) + na * na / (2.0 * kSqrt2 * tau_s) +
         2.0 * tau_s * tau_s * sb * sb;
}

namespace {

// Heading variance while the field references it, rad^2 (see uncertainty.hpp).
double referenced_yaw_variance_rad2(const UncertaintyParams& p, double mag_tau_s, double sb2) {
  const double ng = p.gyro_noise_dps_rthz * kRadPerDeg;
  const double sm = p.mag_heading_deg * kRadPerDeg;
  return ng * ng * mag_tau_s / 2.0 + mag_tau_s * mag_tau_s * sb2 + sm * sm;
}

}  // namespace

AttitudeStd UncertaintyModel::update(double dt_s, double tau_s, LowPassOrder order,
                                     bool accel_rejected, double rate_dps, bool heading_referenced,
                                     double mag_tau_s) {
  UncertaintyState& s = state_;
  const double ng = params_.gyro_noise_dps_rthz * kRadPerDeg;
  if (dt_s <= 0.0) return current(tau_s, order);
  if (!s.stepped) {
    // The filter took its tilt from the first accel sample: variance Na^2 / dt.
    const double na = params_.accel_noise_g_rthz;
    s.tilt_excess_var_rad2 =
        std::fmax(0.0, na * na / dt_s - steady_tilt_variance_rad2(params_, order, tau_s, 0.0));
    s.stepped = true;
  }
  s.rate_ms_dps2 += dt_s / (tau_s + dt_s) * (rate_dps * rate_dps - s.rate_ms_dps2);
  const double sb2 = bias_variance_rad2_s2(params_, s.rate_ms_dps2);
  // Yaw: while referenced it holds the low-pass's variance; once the reference is lost it
  // drifts from there.
  if (heading_referenced) {
    s.unreferenced_s = 0.0;
    s.mag_tau_s = mag_tau_s;
    s.yaw_base_var_rad2 = referenced_yaw_variance_rad2(params_, mag_tau_s, sb2);
  } else {
    s.unreferenced_s += dt_s;
  }
  s.heading_referenced = heading_referenced;
  // Tilt: grows while the corrections are held, decays toward the steady state otherwise.
  if (accel_rejected) {
    s.rejected_s += dt_s;
    s.tilt_excess_var_rad2 += ng * ng * dt_s + 2.0 * sb2 * s.rejected_s * dt_s;
  } else {
    s.rejected_s = 0.0;
    // exp(-x): x = 2 dt / envelope tau is small at any sample rate the filter runs at.
    const double x = 2.0 * dt_s / envelope_tau_s(order, tau_s);
    s.tilt_excess_var_rad2 *= x <= series::kExpNegMax ? series::exp_neg(x) : std::exp(-x);
  }
  return current(tau_s, order);
}

AttitudeStd UncertaintyModel::current(double tau_s, LowPassOrder order) const {
  const double tilt_deg =
      std::sqrt(steady_tilt_variance_rad2(params_, order, tau_s, state_.rate_ms_dps2) +
                state_.tilt_excess_var_rad2) *
      kDegPerRad;
  const double ng = params_.gyro_noise_dps_rthz * kRadPerDeg;
  const double sb2 = bias_variance_rad2_s2(params_, state_.rate_ms_dps2);
  const double t = state_.unreferenced_s;
  const double yaw_var = state_.heading_referenced
                             ? referenced_yaw_variance_rad2(params_, state_.mag_tau_s, sb2)
                             : state_.yaw_base_var_rad2 + ng * ng * t + sb2 * t * t;
  const double yaw_deg = std::sqrt(yaw_var) * kDegPerRad;
  return AttitudeStd{tilt_deg, tilt_deg, yaw_deg};
}

}  // namespace att
