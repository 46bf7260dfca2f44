#pragma once
// Complementary attitude filters. Body frame FRD (x forward, y right, z down); earth
// frame NED. Input is one body-frame sample: accel in g (specific force), gyro in deg/s
// already temperature-compensated. dt[n] = t[n] - t[n-1] from the sample timestamps.
//
// All state is held in the object; update() never allocates and does no I/O.
#include <cstdint>
#include <optional>

#include <Eigen/Geometry>

#include "attitude/types.hpp"

namespace att {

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
  // (minus the residual bias). Default trapezoid, as the issue specifies; interval fits
  // decimated MEMS output better (docs/performance.md: BROAD mean 1.05 -> 0.89 deg).
  Integration integration = Integration::trapezoid;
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

  // Slow residual bias estimation during motion (complementary mode only): the tilt
  // correction rate, mapped back to the body, is integrated with this time constant.
  // Only the two axes that are horizontal at the time are observable. <= 0 disables it.
  double motion_bias_tau_s = 300.0;  // s
};

// Why a sample was refused. Counted by the caller.
enum class Reject : std::uint8_t { none, non_finite, dt_non_positive, dt_too_large };

struct FilterOutput {
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  // body -> NED
  double roll_deg = 0.0;         // right side down positive, (-180, 180]
  double pitch_deg = 0.0;        // nose up positive, [-90, 90]
  double yaw_deg = 0.0;          // clockwise from above positive, (-180, 180], unreferenced
  Vec3 rate_dps = Vec3::Zero();  // body rate used (compensated, minus residual bias)
  Vec3 bias_dps = Vec3::Zero();  // residual gyro bias estimate, body frame
  double dt_s = 0.0;             // dt used for this step (0 on the first sample)
  std::uint32_t flags = 0;       // att::Flag bits owned by the filter
  Reject reject = Reject::none;
};

class Filter {
 public:
  explicit Filter(const FilterParams& params = FilterParams{});
  // Replace parameters; keeps the attitude state (used on reload).
  void set_params(const FilterParams& params);
  const FilterParams& params() const { return params_; }
  // Back to the uninitialised state: the next sample initialises from its accel.
  void reset();

  // Feed one body-frame sample. A rejected sample leaves the state unchanged and
  // returns the previous attitude with kFlagSampleRejected and reject set.
  FilterOutput update(const ImuSample& body);

  const FilterOutput& last() const { return out_; }
  bool initialised() const { return initialised_; }

 private:
  FilterOutput update_paper(const ImuSample& s, double dt);
  FilterOutput update_complementary(const ImuSample& s, double dt);
  double gain(double dt) const;

  // 2nd-order Butterworth low-pass (bilinear transform), coefficients for one dt.
  struct LowPassCoeffs {
    double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
    double dt_s = -1.0, tau_s = -1.0;  // what they were computed for
  };
  // Direct form I history of a 3-axis low-pass: inputs x[n-1], x[n-2], outputs y[n-1], y[n-2].
  struct LowPassState {
    Vec3 x1 = Vec3::Zero(), x2 = Vec3::Zero(), y1 = Vec3::Zero(), y2 = Vec3::Zero();
  };
  void init_from_accel(const ImuSample& s);
  void update_rest(const ImuSample& s, double dt);
  void update_motion_bias(const Eigen::Quaterniond& q_corr, double dt);

  FilterParams params_;
  bool initialised_ = false;
  double t_prev_s_ = 0.0;
  Vec3 gyro_prev_dps_ = Vec3::Zero();
  FilterOutput out_;

  // paper mode: Euler angles, rad
  double roll_ = 0.0, pitch_ = 0.0, yaw_ = 0.0;

  // complementary mode (quasi-inertial accel low-pass, tilt-only correction)
  Eigen::Quaterniond q_gyro_ = Eigen::Quaterniond::Identity();   // body -> quasi-inertial I
  Eigen::Quaterniond q_delta_ = Eigen::Quaterniond::Identity();  // I -> NED (tilt correction)
  LowPassCoeffs acc_coeffs_;                                     // cached for the last (dt, tau)
  LowPassState acc_i_lp_;                                        // low-pass of accel in I, g
  Vec3 bias_dps_ = Vec3::Zero();                                 // residual gyro bias, body, deg/s
  Vec3 rest_gyro_lp_ = Vec3::Zero();  // deg/s, first-order, rest_filter_tau_s
  Vec3 rest_acc_lp_ = Vec3::Zero();   // g
  double rest_time_s_ = 0.0;          // how long the rest conditions have held, s
};

// Tilt (roll, pitch) in rad from a body-frame specific force in g: FRD body,
// roll = atan2(-f_y, -f_z), pitch = atan2(f_x, sqrt(f_y^2 + f_z^2)).
void accel_tilt_rad(const Vec3& accel_g, double* roll, double* pitch);

// ZYX Euler angles (rad) of a body->NED quaternion: yaw, pitch, roll.
void euler_zyx_rad(const Eigen::Quaterniond& q_nb, double* roll, double* pitch, double* yaw);

}  // namespace att
