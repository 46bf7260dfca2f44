// SPDX-License-Identifier: MIT
// The magnetometer's heading step; see heading.hpp for the method.
#include "attitude/heading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "attitude/complementary_filter.hpp"
#include "attitude/rotation.hpp"
#include "attitude/series.hpp"

namespace att {
namespace {

// 1 - exp(-dt / tau): the first-order low-pass gain; tau <= 0 gives 0 (disabled).
double gain_from_tau(double tau_s, double dt_s) {
  if (!(tau_s > 0.0) || !(dt_s > 0.0)) return 0.0;
  const double x = dt_s / tau_s;  // small at the sample rates the gyro and the field come at
  return x <= series::kExpNegMax ? series::one_minus_exp_neg(x) : -std::expm1(-x);
}

// |a - ref| within th (th >= 0).
bool within(double a, double ref, double th) { return std::abs(a - ref) < th; }

}  // namespace

HeadingCorrection::HeadingCorrection(const HeadingParams& params) : params_(params) { reset(); }

void HeadingCorrection::set_params(const HeadingParams& params) {
  params_ = params;
  coeffs_ = HeadingCoefficients{};
}

void HeadingCorrection::reset() {
  state_ = HeadingState{};
  // Until a reference is learned the field counts as disturbed, but there is nothing to
  // reject against: the heading is taken at the reduced gain (and the 1/N floor).
  coeffs_ = HeadingCoefficients{};
}

HeadingCoefficients HeadingCorrection::make_coefficients(const HeadingParams& p, double dt_s) {
  HeadingCoefficients c;
  c.dt_s = dt_s;
  c.k = gain_from_tau(p.tau_s, dt_s);
  c.k_ref = gain_from_tau(p.ref_tau_s, dt_s);
  if (p.current_tau_s > 0.0 && dt_s > 0.0) {
    const LowPassCoefficients lp = ComplementaryFilter::butterworth_lowpass(p.current_tau_s, dt_s);
    c.b0 = lp.b0;
    c.b1 = lp.b1;
    c.b2 = lp.b2;
    c.a1 = lp.a1;
    c.a2 = lp.a2;
  }
  return c;
}

void HeadingCorrection::update_gyro(const Vec3& rate_dps, double dt_s) {
  const double g = gain_from_tau(params_.gyro_lp_tau_s, dt_s);
  state_.gyro_lp_dps +=
      (params_.gyro_lp_tau_s > 0.0 ? g : 1.0) * (rate_dps.norm() - state_.gyro_lp_dps);
}

void HeadingCorrection::track_disturbance(double norm_uT, double dip_rad, double dt_s,
                                          const HeadingCoefficients& c) {
  HeadingState& s = state_;
  const HeadingParams& p = params_;
  const double dip_th = p.dip_th_deg * kRadPerDeg;
  // Against the reference: a field that matches it for min_undisturbed_s is undisturbed,
  // and the reference then follows it slowly (a slow change of place or temperature).
  if (within(norm_uT, s.ref_norm_uT, p.norm_th * s.ref_norm_uT) &&
      within(dip_rad, s.ref_dip_rad, dip_th)) {
    s.undisturbed_s += dt_s;
    if (s.undisturbed_s >= p.min_undisturbed_s) {
      s.disturbed = false;
      s.ref_norm_uT += c.k_ref * (norm_uT - s.ref_norm_uT);
      s.ref_dip_rad += c.k_ref * (dip_rad - s.ref_dip_rad);
    }
  } else {
    s.undisturbed_s = 0.0;
    s.disturbed = true;
  }
  // A new field: consistent with itself while the body turns (a disturbance fixed in the
  // room changes as the body moves through it; the earth's field, or one fixed to the
  // board, does not), for new_time_s, replaces the reference.
  if (within(norm_uT, s.candidate_norm_uT, p.norm_th * s.candidate_norm_uT) &&
      within(dip_rad, s.candidate_dip_rad, dip_th)) {
    // The first reference may also be learned at rest (a vehicle switched on standing
    // still has no other field to go by); a later one only while turning.
    if (s.gyro_lp_dps >= p.new_min_gyro_dps || (s.ref_norm_uT == 0.0 && p.first_at_rest))
      s.candidate_s += dt_s;
    s.candidate_norm_uT += c.k_ref * (norm_uT - s.candidate_norm_uT);
    s.candidate_dip_rad += c.k_ref * (dip_rad - s.candidate_dip_rad);
    const double needed = s.ref_norm_uT == 0.0 ? p.new_first_time_s : p.new_time_s;
    if (s.disturbed && s.candidate_s >= needed) {
      s.ref_norm_uT = s.candidate_norm_uT;
      s.ref_dip_rad = s.candidate_dip_rad;
      s.disturbed = false;
      s.undisturbed_s = p.min_undisturbed_s;
      ++s.references_learned;
    }
  } else {
    s.candidate_s = 0.0;
    s.candidate_norm_uT = norm_uT;
    s.candidate_dip_rad = dip_rad;
  }
}

double HeadingCorrection::gain(double dt_s, const HeadingCoefficients& c) {
  HeadingState& s = state_;
  const HeadingParams& p = params_;
  double k = c.k;
  bool rejecting = false;
  if (p.disturbance_rejection) {
    if (s.disturbed && s.ref_norm_uT > 0.0 && s.reject_s <= p.max_rejection_s) {
      s.reject_s += dt_s;  // off the reference: bridged by the gyro
      k = 0.0;
      rejecting = true;
    } else if (s.disturbed) {
      // No reference yet, or rejected too long: the field is all there is.
      k /= p.rejection_factor;
    } else {
      s.reject_s = std::max(s.reject_s - p.rejection_factor * dt_s, 0.0);
    }
  }
  if (s.k_init > 0.0 && !rejecting) {  // a rejection holds the start-up too
    // Start-up: at least 1/N on the N-th sample, until 1/N falls below dt / tau_s.
    k = std::max(k, s.k_init);
    s.k_init = s.k_init / (s.k_init + 1.0);
    if (!(s.k_init * p.tau_s >= dt_s)) s.k_init = 0.0;
  }
  return p.tau_s > 0.0 ? k : 0.0;
}

HeadingStep HeadingCorrection::update(const Eigen::Quaterniond& q_pre, const Vec3& mag_body_uT,
                                      double t_s) {
  HeadingState& s = state_;
  HeadingStep step;
  const Vec3 m_n = q_pre * mag_body_uT;
  const double norm = m_n.norm();
  if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(t_s)) return step;  // no field

  // The interval since the last sample sets the gains; the first sample has none (its
  // gain is the start-up floor, 1).
  const double dt_s = s.started ? std::clamp(t_s - s.t_last_s, 0.0, params_.timeout_s) : 0.0;
  if (!coefficients_fit_dt(coeffs_.dt_s, dt_s)) coeffs_ = make_coefficients(params_, dt_s);
  const HeadingCoefficients& c = coeffs_;

  if (params_.disturbance_rejection) {
    const double dip = std::asin(std::clamp(m_n.z() / norm, -1.0, 1.0));  // NED z down
    if (!s.started || params_.current_tau_s <= 0.0 || dt_s <= 0.0) {
      const Vec3 x(norm, dip, 0.0);  // the low-pass at steady state on this sample
      s.norm_dip_lp_x1 = s.norm_dip_lp_x2 = s.norm_dip_lp_y1 = s.norm_dip_lp_y2 = x;
      s.norm_uT = norm;
      s.dip_rad = dip;
    } else {
      const Vec3 x(norm, dip, 0.0);
      const Vec3 y = c.b0 * x + c.b1 * s.norm_dip_lp_x1 + c.b2 * s.norm_dip_lp_x2 -
                     c.a1 * s.norm_dip_lp_y1 - c.a2 * s.norm_dip_lp_y2;
      s.norm_dip_lp_x2 = s.norm_dip_lp_x1;
      s.norm_dip_lp_x1 = x;
      s.norm_dip_lp_y2 = s.norm_dip_lp_y1;
      s.norm_dip_lp_y1 = y;
      s.norm_uT = y.x();
      s.dip_rad = y.y();
    }
    track_disturbance(s.norm_uT, s.dip_rad, dt_s, c);
  }

  // The turn about the vertical that puts the field's horizontal part at the
  // declination (azimuth from north toward east).
  const double target = params_.declination_deg * kRadPerDeg - std::atan2(m_n.y(), m_n.x());
  step.disagreement_rad = wrap_pi(target - s.delta_rad);
  step.gain = gain(dt_s, c);
  step.disturbed = params_.disturbance_rejection && s.disturbed;
  s.delta_rad = wrap_pi(s.delta_rad + step.gain * step.disagreement_rad);
  s.corrected = step.gain > 0.0;
  s.started = true;
  s.t_last_s = t_s;
  return step;
}

Eigen::Quaterniond HeadingCorrection::apply(const Eigen::Quaterniond& q_pre) const {
  const double h = 0.5 * state_.delta_rad;
  return (Eigen::Quaterniond(std::cos(h), 0.0, 0.0, std::sin(h)) * q_pre).normalized();
}

bool HeadingCorrection::referenced(double t_s) const {
  return state_.started && state_.corrected && t_s - state_.t_last_s <= params_.timeout_s;
}

}  // namespace att
