// SPDX-License-Identifier: MIT
#pragma once
// Vibration, clipping and linear acceleration: the IMU health figures PX4 reports
// (vehicle_imu_status: accel/gyro vibration metric, clip counts per axis), as a small
// pure stage the pipeline runs on every chip-frame sample.
//
//   vibration  per axis, the RMS over a window (1 s) of the signal after a first-order
//              high-pass (cut-off 10 Hz): body motion below the cut-off is taken out,
//              engine and propeller vibration above it stays. A sine of amplitude A at
//              f reads A/sqrt(2) * |H(f)|, |H| the high-pass's gain at f (about
//              (f/fc)/sqrt(1+(f/fc)^2)); the figure changes once per window.
//   clipping   per chip axis, the samples whose reading is within one LSB of the
//              full-scale code (|raw| >= 32766 of an int16 converter). Never reset.
//   linear_accel  the specific force with gravity removed, body and NED frames.
#include <array>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "attitude/types.hpp"

namespace att {

// The readings at which a converter clips, in units (chip frame, either sign): a
// reading with |v| >= the level counts. +inf: the driver does not say (never counts).
struct ClipLevels {
  double accel_g = std::numeric_limits<double>::infinity();
  double gyro_dps = std::numeric_limits<double>::infinity();
};
// The clip level of a 16-bit converter with `units_per_lsb`: half an LSB below the code
// 32766, so 32766, 32767 and -32766..-32768 count, 32765 does not.
double int16_clip_level(double units_per_lsb);

struct VibrationParams {
  double highpass_hz = 10.0;  // first-order high-pass cut-off, Hz
  double window_s = 1.0;      // RMS window, s
  ClipLevels clip;
};

// Plain data (std::array, not Eigen): the loop publishes it through a SeqLock.
struct VibrationStatus {
  std::array<double, 3> accel_g{};            // RMS of the high-passed accel, last full window, g
  std::array<double, 3> gyro_dps{};           // ... of the gyro, deg/s
  std::array<std::uint32_t, 3> accel_clip{};  // clipped samples per chip axis (x, y, z)
  std::array<std::uint32_t, 3> gyro_clip{};
};

class Vibration {
 public:
  explicit Vibration(const VibrationParams& params = VibrationParams{}) : params_(params) {}
  void set_params(const VibrationParams& params) { params_ = params; }
  // One chip-frame sample, in time order. Allocation-free.
  void step(const ImuSample& chip);
  const VibrationStatus& status() const { return status_; }

 private:
  VibrationParams params_;
  VibrationStatus status_;
  bool started_ = false;
  double prev_t_s_ = 0.0;
  double window_start_s_ = 0.0;
  Vec3 accel_in_ = Vec3::Zero();  // last input, for the high-pass's difference
  Vec3 gyro_in_ = Vec3::Zero();
  Vec3 accel_hp_ = Vec3::Zero();  // high-pass outputs
  Vec3 gyro_hp_ = Vec3::Zero();
  Vec3 accel_sq_ = Vec3::Zero();  // sums of squares in the current window
  Vec3 gyro_sq_ = Vec3::Zero();
  int window_n_ = 0;
};

struct LinearAccel {
  Vec3 body_g = Vec3::Zero();  // body frame (FRD), g
  Vec3 ned_g = Vec3::Zero();   // NED frame (z down), g
};
// Gravity removed from the specific force: a = f + g, g = (0, 0, 1) g in NED (the
// accel reads -g at rest, +1 g on the axis pointing up).
LinearAccel linear_accel(const Eigen::Quaterniond& q_nb, const Vec3& accel_body_g);

}  // namespace att
