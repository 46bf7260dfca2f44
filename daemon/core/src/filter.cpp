// Complementary attitude filters, see filter.hpp for frames, signs and units.
//
// complementary mode, in short: the gyro alone propagates q_gyro (body -> quasi-inertial
// frame I). Each accel sample is rotated into I and low-passed there; because I does not
// turn with the body, the low-pass averages linear acceleration away without lagging
// behind rotations (the quasi-inertial-frame idea of Laidig & Seel, "VQF", Information
// Fusion 91, 2023). A second quaternion q_delta (I -> NED) is then tilted each step so
// that the filtered accel points straight up in NED. q_delta only ever turns about a
// horizontal axis, so heading comes from the gyro alone.
#include "attitude/filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "attitude/flags.hpp"

namespace att {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRadPerDeg = kPi / 180.0;

// Angle wrapped to (-pi, pi].
double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// atan2's [-pi, pi] to (-pi, pi]: the same as wrap_pi for such an angle (remainder
// returns it unchanged), without the remainder call (144 of the 1675 instructions of a
// complementary update, docs/performance.md).
double half_open_pi(double a) { return a <= -kPi ? a + 2.0 * kPi : a; }

// R_nb = Rz(yaw) * Ry(pitch) * Rx(roll) as a quaternion (ZYX, body -> NED).
Eigen::Quaterniond quat_from_euler(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                            Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

// Rotation by the vector angle*axis (rad), exact exponential map.
Eigen::Quaterniond quat_from_rotation_vector(const Vec3& v_rad) {
  const double angle = v_rad.norm();
  if (angle < 1e-12) {
    // Second-order series; normalised by the caller.
    return Eigen::Quaterniond(1.0, 0.5 * v_rad.x(), 0.5 * v_rad.y(), 0.5 * v_rad.z());
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * v_rad.x(), s * v_rad.y(), s * v_rad.z());
}

// Smallest rotation taking the unit vector u onto "up" in NED, (0, 0, -1). Its axis
// u x up = (-u_y, u_x, 0) is horizontal, so heading is untouched.
Eigen::Quaterniond tilt_to_up(const Vec3& u) {
  const double w2 = 0.5 * (1.0 - u.z());  // cos^2(angle/2), from 1 + u.up = 1 - u_z
  if (w2 < 1e-12) {
    return Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);  // u points down: any horizontal axis, 180 deg
  }
  // Normalised (1 + u.up, u x up) = (1 - u_z, -u_y, u_x, 0) / sqrt(2 (1 - u_z)).
  const double w = std::sqrt(w2);
  const double s = 0.5 / w;
  return Eigen::Quaterniond(w, -u.y() * s, u.x() * s, 0.0);
}

// True when every component of the sample we use is finite.
bool finite_sample(const ImuSample& s) {
  return std::isfinite(s.t_s) && s.accel_g.allFinite() && s.gyro_dps.allFinite();
}

// Butterworth 2nd-order low-pass with cutoff fc = 1 / (2 pi tau_s), bilinear transform
// with pre-warping. The cutoff is held below Nyquist so a tiny tau stays stable.
void lowpass_coeffs(double tau_s, double dt_s, double* b0, double* b1, double* b2, double* a1,
                    double* a2) {
  const double warp = std::min(dt_s / (2.0 * tau_s), 0.45 * kPi);  // pi * fc * dt
  const double c = std::tan(warp);
  const double c2 = c * c;
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * c + c2);
  *b0 = c2 * norm;
  *b1 = 2.0 * *b0;
  *b2 = *b0;
  *a1 = 2.0 * (c2 - 1.0) * norm;
  *a2 = (1.0 - std::numbers::sqrt2 * c + c2) * norm;
}

// The rate (deg/s) that, times dt[n], is the gyro increment of step n under `rule`
// (see Integration in filter.hpp).
Vec3 increment_rate(Integration rule, const Vec3& prev_dps, const Vec3& cur_dps) {
  switch (rule) {
    case Integration::rectangle: return prev_dps;
    case Integration::interval: return cur_dps;
    case Integration::trapezoid: break;
  }
  return 0.5 * (prev_dps + cur_dps);
}

// Per-axis clamp to [-limit, limit].
Vec3 clamp_abs(const Vec3& v, double limit) {
  return v.cwiseMax(Vec3::Constant(-limit)).cwiseMin(Vec3::Constant(limit));
}

}  // namespace

void accel_tilt_rad(const Vec3& accel_g, double* roll, double* pitch) {
  *roll = std::atan2(-accel_g.y(), -accel_g.z());
  *pitch = std::atan2(accel_g.x(), std::hypot(accel_g.y(), accel_g.z()));
}

void euler_zyx_rad(const Eigen::Quaterniond& q_nb, double* roll, double* pitch, double* yaw) {
  const Eigen::Matrix3d r = q_nb.normalized().toRotationMatrix();
  *roll = half_open_pi(std::atan2(r(2, 1), r(2, 2)));
  *pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  *yaw = half_open_pi(std::atan2(r(1, 0), r(0, 0)));
}

Filter::Filter(const FilterParams& params) : params_(params) { reset(); }

void Filter::set_params(const FilterParams& params) { params_ = params; }

void Filter::reset() {
  initialised_ = false;
  t_prev_s_ = 0.0;
  gyro_prev_dps_.setZero();
  out_ = FilterOutput{};
  out_.flags = kFlagInitializing | kFlagYawUnreferenced;
  roll_ = pitch_ = yaw_ = 0.0;
  q_gyro_.setIdentity();
  q_delta_.setIdentity();
  acc_coeffs_ = LowPassCoeffs{};
  acc_i_lp_ = LowPassState{};
  bias_dps_.setZero();
  rest_gyro_lp_.setZero();
  rest_acc_lp_.setZero();
  rest_time_s_ = 0.0;
}

double Filter::gain(double dt) const { return params_.k ? *params_.k : dt / (params_.tau_s + dt); }

FilterOutput Filter::update(const ImuSample& body) {
  Reject why = Reject::none;
  double dt = 0.0;
  if (!finite_sample(body)) {
    why = Reject::non_finite;
  } else if (initialised_) {
    dt = body.t_s - t_prev_s_;
    if (!(dt > 0.0)) {
      why = Reject::dt_non_positive;
    } else if (dt > params_.dt_max_s) {
      why = Reject::dt_too_large;
      // Attitude kept, but re-anchor the clock: otherwise one gap would make every
      // later sample "too late" as well.
      t_prev_s_ = body.t_s;
      gyro_prev_dps_ = body.gyro_dps;
    }
  }
  if (why != Reject::none) {
    FilterOutput rejected = out_;
    rejected.flags |= kFlagSampleRejected;
    rejected.reject = why;
    return rejected;
  }

  if (!initialised_) {
    init_from_accel(body);
  } else if (params_.mode == FilterMode::paper) {
    out_ = update_paper(body, dt);
  } else {
    out_ = update_complementary(body, dt);
  }
  t_prev_s_ = body.t_s;
  gyro_prev_dps_ = body.gyro_dps;
  return out_;
}

void Filter::init_from_accel(const ImuSample& s) {
  double roll = 0.0, pitch = 0.0;
  accel_tilt_rad(s.accel_g, &roll, &pitch);
  roll_ = roll;
  pitch_ = pitch;
  yaw_ = 0.0;
  q_gyro_ = quat_from_euler(roll, pitch, 0.0);
  q_delta_.setIdentity();
  // Low-pass history at steady state on the first sample (DC gain is 1).
  const Vec3 acc_i = q_gyro_ * s.accel_g;
  acc_i_lp_ = LowPassState{acc_i, acc_i, acc_i, acc_i};
  rest_gyro_lp_ = s.gyro_dps;
  rest_acc_lp_ = s.accel_g;
  rest_time_s_ = 0.0;
  initialised_ = true;

  out_ = FilterOutput{};
  out_.q_nb = q_gyro_;
  out_.roll_deg = roll * kDegPerRad;
  out_.pitch_deg = pitch * kDegPerRad;
  out_.yaw_deg = 0.0;
  out_.rate_dps = s.gyro_dps - bias_dps_;
  out_.bias_dps = bias_dps_;
  out_.flags = kFlagYawUnreferenced;
}

FilterOutput Filter::update_paper(const ImuSample& s, double dt) {
  const Vec3 omega_rad =
      increment_rate(params_.integration, gyro_prev_dps_, s.gyro_dps) * kRadPerDeg;
  const Vec3 delta = omega_rad * dt;  // rad, per body axis (the seed treats them as Euler rates)
  const double k = gain(dt);
  double roll_acc = 0.0, pitch_acc = 0.0;
  accel_tilt_rad(s.accel_g, &roll_acc, &pitch_acc);

  // Roll is blended on the circle: (1-K) a + K b taken along the short arc from a to b.
  const double roll_pred = roll_ + delta.x();
  roll_ = wrap_pi(roll_pred + k * wrap_pi(roll_acc - roll_pred));
  pitch_ = (1.0 - k) * (pitch_ + delta.y()) + k * pitch_acc;
  yaw_ = wrap_pi(yaw_ + delta.z());

  FilterOutput o;
  o.q_nb = quat_from_euler(roll_, pitch_, yaw_);
  // Angles re-read from q so they stay in their documented ranges.
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  euler_zyx_rad(o.q_nb, &roll, &pitch, &yaw);
  o.roll_deg = roll * kDegPerRad;
  o.pitch_deg = pitch * kDegPerRad;
  o.yaw_deg = yaw * kDegPerRad;
  o.rate_dps = s.gyro_dps;
  o.dt_s = dt;
  o.flags = kFlagYawUnreferenced;
  return o;
}

void Filter::update_rest(const ImuSample& s, double dt) {
  const double a = dt / (params_.rest_filter_tau_s + dt);
  rest_gyro_lp_ += a * (s.gyro_dps - rest_gyro_lp_);
  rest_acc_lp_ += a * (s.accel_g - rest_acc_lp_);
  // Still: the mean rate is (nearly) the bias, the rate noise is small, and the accel
  // does not move about its mean.
  const double th_gyro = params_.rest_gyro_dps;
  const bool still = (rest_gyro_lp_ - bias_dps_).norm() < th_gyro &&
                     (s.gyro_dps - rest_gyro_lp_).norm() < th_gyro &&
                     (s.accel_g - rest_acc_lp_).norm() < params_.rest_accel_g;
  rest_time_s_ = still ? rest_time_s_ + dt : 0.0;
  if (rest_time_s_ >= params_.rest_time_s) {
    const double b = dt / (params_.bias_tau_s + dt);
    bias_dps_ = clamp_abs(bias_dps_ + b * (s.gyro_dps - bias_dps_), params_.bias_max_dps);
  }
}

void Filter::update_motion_bias(const Eigen::Quaterniond& q_corr, double dt) {
  // q_corr turns NED by the tilt error the gyro left behind this step. A residual body
  // bias e makes the estimate drift at R_nb e, so the correction rate is about -R_nb e
  // (horizontal part only): integrate e = -R_bn * rate_corr into the bias.
  const Vec3 v(q_corr.x(), q_corr.y(), q_corr.z());
  const double angle = 2.0 * std::atan2(v.norm(), std::abs(q_corr.w()));
  if (angle < 1e-15) return;
  const Vec3 rate_corr_n_dps = (q_corr.w() < 0.0 ? -v : v).normalized() * (angle / dt * kDegPerRad);
  const Eigen::Quaterniond q_nb = q_delta_ * q_gyro_;
  const Vec3 e_b = -(q_nb.conjugate() * rate_corr_n_dps);
  const double g = dt / (params_.motion_bias_tau_s + dt);
  bias_dps_ = clamp_abs(bias_dps_ + g * e_b, params_.bias_max_dps);
}

FilterOutput Filter::update_complementary(const ImuSample& s, double dt) {
  FilterOutput o;
  o.flags = kFlagYawUnreferenced;
  o.dt_s = dt;

  // Gyro-only propagation with the body rate of the integration rule, minus the bias.
  const Vec3 rate_dps = increment_rate(params_.integration, gyro_prev_dps_, s.gyro_dps) - bias_dps_;
  q_gyro_ = (q_gyro_ * quat_from_rotation_vector(rate_dps * (kRadPerDeg * dt))).normalized();

  bool at_rest = false;
  if (params_.rest_bias) {
    update_rest(s, dt);
    at_rest = rest_time_s_ >= params_.rest_time_s;
  }

  // The low-pass in I sees every sample, also those with a large linear acceleration:
  // dropping them would bias its mean (e.g. diagonal shaking, where only one half of the
  // swing has | |a| - 1 g | large). Rejection only holds the tilt correction; it resumes
  // toward the filtered vertical once the magnitude is plausible again.
  const double acc_norm = s.accel_g.norm();
  const bool accel_ok = std::abs(acc_norm - 1.0) <= params_.accel_reject_g;
  if (!accel_ok) o.flags |= kFlagAccelRejected;

  // Time constant of the accel low-pass: tau_s, or the one that gives K = k at this dt.
  const double tau = params_.k ? dt * (1.0 - *params_.k) / *params_.k : params_.tau_s;
  LowPassCoeffs& c = acc_coeffs_;
  if (c.dt_s != dt || c.tau_s != tau) {
    lowpass_coeffs(tau, dt, &c.b0, &c.b1, &c.b2, &c.a1, &c.a2);
    c.dt_s = dt;
    c.tau_s = tau;
  }
  LowPassState& h = acc_i_lp_;
  const Vec3 acc_i = q_gyro_ * s.accel_g;
  const Vec3 y = c.b0 * acc_i + c.b1 * h.x1 + c.b2 * h.x2 - c.a1 * h.y1 - c.a2 * h.y2;
  h.x2 = h.x1;
  h.x1 = acc_i;
  h.y2 = h.y1;
  h.y1 = y;

  const Vec3 up_n = q_delta_ * y;
  const double n = up_n.norm();
  if (accel_ok && n > 1e-6) {
    const Eigen::Quaterniond q_corr = tilt_to_up(up_n / n);
    q_delta_ = (q_corr * q_delta_).normalized();
    if (params_.motion_bias_tau_s > 0.0 && !at_rest) update_motion_bias(q_corr, dt);
  }
  if (at_rest) o.flags |= kFlagAtRest;

  o.q_nb = (q_delta_ * q_gyro_).normalized();
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  euler_zyx_rad(o.q_nb, &roll, &pitch, &yaw);
  o.roll_deg = roll * kDegPerRad;
  o.pitch_deg = pitch * kDegPerRad;
  o.yaw_deg = yaw * kDegPerRad;
  o.rate_dps = s.gyro_dps - bias_dps_;  // current sample, for the outputs (no half-step lag)
  o.bias_dps = bias_dps_;
  return o;
}

}  // namespace att
