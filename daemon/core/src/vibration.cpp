// SPDX-License-Identifier: MIT
#include "attitude/vibration.hpp"

#include <cmath>
#include <numbers>

namespace att {

double int16_clip_level(double units_per_lsb) { return (32766.0 - 0.5) * units_per_lsb; }

void Vibration::step(const ImuSample& chip) {
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (std::fabs(chip.accel_g[i]) >= params_.clip.accel_g) ++status_.accel_clip[u];
    if (std::fabs(chip.gyro_dps[i]) >= params_.clip.gyro_dps) ++status_.gyro_clip[u];
  }
  if (!chip.accel_g.allFinite() || !chip.gyro_dps.allFinite()) return;
  if (!started_ || !(chip.t_s > prev_t_s_)) {
    // The first sample (or time going back): the high-pass starts from it at rest, so a
    // constant (gravity) gives no step.
    started_ = true;
    prev_t_s_ = chip.t_s;
    window_start_s_ = chip.t_s;
    accel_in_ = chip.accel_g;
    gyro_in_ = chip.gyro_dps;
    accel_hp_.setZero();
    gyro_hp_.setZero();
    accel_sq_.setZero();
    gyro_sq_.setZero();
    window_n_ = 0;
    return;
  }
  // y[n] = a (y[n-1] + x[n] - x[n-1]), a = RC / (RC + dt), RC = 1 / (2 pi fc).
  const double dt_s = chip.t_s - prev_t_s_;
  const double rc_s = 1.0 / (2.0 * std::numbers::pi * params_.highpass_hz);
  const double a = rc_s / (rc_s + dt_s);
  accel_hp_ = a * (accel_hp_ + chip.accel_g - accel_in_);
  gyro_hp_ = a * (gyro_hp_ + chip.gyro_dps - gyro_in_);
  accel_in_ = chip.accel_g;
  gyro_in_ = chip.gyro_dps;
  prev_t_s_ = chip.t_s;
  // A sample at or past the window's end closes it and opens the next.
  if (chip.t_s - window_start_s_ >= params_.window_s && window_n_ > 0) {
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      status_.accel_g[u] = std::sqrt(accel_sq_[i] / window_n_);
      status_.gyro_dps[u] = std::sqrt(gyro_sq_[i] / window_n_);
    }
    accel_sq_.setZero();
    gyro_sq_.setZero();
    window_n_ = 0;
    window_start_s_ = chip.t_s;
  }
  accel_sq_ += accel_hp_.cwiseAbs2();
  gyro_sq_ += gyro_hp_.cwiseAbs2();
  ++window_n_;
}

LinearAccel linear_accel(const Eigen::Quaterniond& q_nb, const Vec3& accel_body_g) {
  const Vec3 gravity_ned(0.0, 0.0, 1.0);
  LinearAccel out;
  out.ned_g = q_nb * accel_body_g + gravity_ned;
  out.body_g = accel_body_g + q_nb.conjugate() * gravity_ned;
  return out;
}

}  // namespace att
