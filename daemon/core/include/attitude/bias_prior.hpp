// SPDX-License-Identifier: MIT
#pragma once
// What the residual gyro bias can be: the prior the rest-bias estimate is gated by.
//
// The residual bias is what the gyro reads at rest after the tempcal model's
// prediction at the current temperature is subtracted, so the prior's mean is 0. Its
// 1-sigma, per body axis:
//  - no model: the chip's datasheet spread (PS-MPU-6000A-00 rev 3.4, table 6.1: initial
//    ZRO tolerance +-20 deg/s at 25 degC);
//  - a model: its fit residual and the unit's own repeatability inside the model's
//    range, plus the datasheet's drift slope for every degC the temperature lies
//    outside it (coverage).
// The estimate's own variance starts at the prior's, shrinks with each rest sample it
// takes (the gain it is updated with), and grows again with the time and the
// temperature change since the last confirmed rest (a random walk, and the drift slope
// the model does not capture), never past the prior's. A rest whose mean rate lies
// more than gate_sigma of that spread (and the rate noise) from the estimate is no
// rest: a rotation about gravity leaves the accel unchanged, and only the prior can
// tell a slow turn from a bias.
#include <cmath>
#include <limits>

#include "attitude/types.hpp"

namespace att {

struct BiasPriorParams {
  // 1-sigma of the bias without a model, deg/s: the datasheet's initial ZRO tolerance.
  double spread_dps = 20.0;
  // Growth of the bias's 1-sigma per degC of temperature change since the last rest
  // without a model, and per degC outside the model's range with one, deg/s/degC: the
  // datasheet's ZRO variation of +-20 deg/s over -40..85 degC, i.e. 20 / 125.
  double temp_dps_per_c = 0.16;
  // Growth of the bias's 1-sigma with time since the last rest (rate random walk),
  // deg/s/sqrt(s).
  double walk_dps_per_sqrt_s = 0.01;
  // 1-sigma of a tempcal model inside its range, beside its fit residual: the unit's
  // turn-on repeatability and what the model misses, deg/s.
  double model_dps = 0.2;
  // Rate noise of one gyro sample, deg/s (datasheet total RMS noise at DLPFCFG=2): the
  // floor of the gate and the measurement noise of a rest sample.
  double noise_dps = 0.05;
  // A rest sample whose low-passed rate is more than this many sigma from the estimate,
  // on any axis, is rejected. <= 0 disables the gate (every rest is taken).
  double gate_sigma = 3.0;

  // The tempcal model the prior describes (set by the pipeline from [tempcal], not
  // from [filter]): whether one compensates the gyro, its range (the narrowest of the
  // chip axes'), and its fit residual (the largest), deg/s.
  bool model = false;
  double model_t_min_c = 0.0;
  double model_t_max_c = 0.0;
  double model_residual_dps = 0.0;
};

// The prior's variance at temp_c, deg^2/s^2 (the same on every axis). A temperature
// that is not finite counts as inside the model's range.
inline double bias_prior_var(const BiasPriorParams& p, double temp_c) {
  if (!p.model) return p.spread_dps * p.spread_dps;
  double outside_c = 0.0;
  if (std::isfinite(temp_c))
    outside_c = std::fmax(p.model_t_min_c - temp_c, 0.0) + std::fmax(temp_c - p.model_t_max_c, 0.0);
  const double s = p.model_dps + p.temp_dps_per_c * outside_c;
  return s * s + p.model_residual_dps * p.model_residual_dps;
}

// The estimate's own uncertainty between rests.
struct BiasPriorState {
  Vec3 var_rest =
      Vec3::Constant(-1.0);   // variance after the last rest sample, deg^2/s^2 (< 0: none yet)
  double since_rest_s = 0.0;  // time since the last rest sample taken, s
  double temp_rest_c = std::numeric_limits<double>::quiet_NaN();  // temperature then, degC
};

// The estimate's variance now, per axis: the last rest's grown by the time and the
// temperature change since, capped by the prior's (before any rest: the prior's).
inline Vec3 bias_estimate_var(const BiasPriorParams& p, const BiasPriorState& s, double temp_c) {
  const double prior = bias_prior_var(p, temp_c);
  if (s.var_rest.x() < 0.0) return Vec3::Constant(prior);
  const double dtemp =
      std::isfinite(temp_c) && std::isfinite(s.temp_rest_c) ? temp_c - s.temp_rest_c : 0.0;
  // Inside a model's range the model predicts the temperature's effect; without one
  // the datasheet's slope bounds it.
  const double slope = p.model ? 0.0 : p.temp_dps_per_c * dtemp;
  const double grow =
      p.walk_dps_per_sqrt_s * p.walk_dps_per_sqrt_s * s.since_rest_s + slope * slope;
  return (s.var_rest.array() + grow).min(prior).matrix();
}

// Whether a rest whose low-passed rate is rate_dps is plausible for the estimate
// bias_dps with variance var (bias_estimate_var): every axis within gate_sigma of
// sqrt(var + noise^2).
inline bool bias_rest_plausible(const BiasPriorParams& p, const Vec3& rate_dps,
                                const Vec3& bias_dps, const Vec3& var) {
  if (p.gate_sigma <= 0.0) return true;
  const Vec3 limit = p.gate_sigma * (var.array() + p.noise_dps * p.noise_dps).sqrt().matrix();
  return ((rate_dps - bias_dps).cwiseAbs().array() <= limit.array()).all();
}

// The gain one rest sample is taken with: at least the rest filter's (gain_min, from
// bias_tau_s), and the Kalman gain var / (var + noise^2) while the estimate is less
// certain than that (the first rest after start), held to 4 gain_min: a faster start
// moved the BROAD trials' figures by more than it won. *var becomes the estimate's
// variance after the update, (1 - g)^2 var + g^2 noise^2, whatever the gain.
inline Vec3 bias_rest_gain(const BiasPriorParams& p, double gain_min, Vec3* var) {
  constexpr double kGainMax = 4.0;
  const double r = p.noise_dps * p.noise_dps;
  Vec3 g;
  for (int i = 0; i < 3; ++i) {
    g[i] = std::fmax(gain_min, std::fmin(kGainMax * gain_min, (*var)[i] / ((*var)[i] + r)));
    (*var)[i] = (1.0 - g[i]) * (1.0 - g[i]) * (*var)[i] + g[i] * g[i] * r;
  }
  return g;
}

// The limit the estimate is held to around the prior's mean (0): gate_sigma of the
// prior's sigma at temp_c, deg/s; +inf without a gate.
inline double bias_prior_limit_dps(const BiasPriorParams& p, double temp_c) {
  if (p.gate_sigma <= 0.0) return std::numeric_limits<double>::infinity();
  return p.gate_sigma * std::sqrt(bias_prior_var(p, temp_c));
}

}  // namespace att
