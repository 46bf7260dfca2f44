// SPDX-License-Identifier: MIT
#include "attitude/paper_filter.hpp"

#include <numbers>

#include "attitude/rotation.hpp"

namespace att {
namespace {}  // namespace

double PaperFilter::gain(const FilterParams& p, double dt_s) {
  return p.k ? *p.k : dt_s / (p.tau_s + dt_s);
}

void PaperFilter::init(const Vec3& accel_g, const Vec3& gyro_dps) {
  accel_tilt_rad(accel_g, &state_.roll_rad, &state_.pitch_rad);
  state_.yaw_rad = 0.0;
  state_.gyro_last_dps = gyro_dps;
}

void PaperFilter::update_gyro(const Vec3& gyro_dps, double dt_s) {
  const Vec3 omega_rad =
      increment_rate(params_.integration, state_.gyro_last_dps, gyro_dps) * kRadPerDeg;
  const Vec3 delta = omega_rad * dt_s;  // rad, per body axis (the seed treats them as Euler rates)
  state_.roll_rad += delta.x();         // wrapped by the accel step's blend on the circle
  state_.pitch_rad += delta.y();
  state_.yaw_rad = wrap_pi(state_.yaw_rad + delta.z());
  state_.gyro_last_dps = gyro_dps;
}

void PaperFilter::update_acc(const Vec3& accel_g, double dt_s) {
  const double k = gain(params_, dt_s);
  double roll_acc = 0.0, pitch_acc = 0.0;
  accel_tilt_rad(accel_g, &roll_acc, &pitch_acc);
  // Roll is blended on the circle: (1-K) a + K b taken along the short arc from a to b.
  const double roll = state_.roll_rad;
  state_.roll_rad = wrap_pi(roll + k * wrap_pi(roll_acc - roll));
  state_.pitch_rad = (1.0 - k) * state_.pitch_rad + k * pitch_acc;
}

Eigen::Quaterniond PaperFilter::quat() const {
  return quat_from_euler(state_.roll_rad, state_.pitch_rad, state_.yaw_rad);
}

}  // namespace att
