// SPDX-License-Identifier: MIT
#pragma once
// The magnetometer step: heading only. The accelerometer owns inclination (the tilt the
// mode's filter estimates, q_pre: body -> NED with an arbitrary heading); this stage owns
// one angle, delta, a turn about the NED vertical, and the output is Rz(delta) q_pre. A
// magnetometer sample can therefore never tilt the estimate: a disturbed field at worst
// turns the heading.
//
// Each sample: the field is brought into the pre-heading earth frame (m_n = q_pre m_b);
// its horizontal direction says where magnetic north is, and delta moves toward the
// angle that puts it at the declination, through a first-order low-pass with tau_s
// (gain 1 - exp(-dt / tau_s)); the first samples take at least 1/N (N = 1, 2, ...) so
// the heading is found at once rather than after tau_s.
//
// Disturbance rejection, in the manner of VQF's (D. Laidig, T. Seel, "VQF: Highly
// accurate IMU orientation estimation with bias estimation and magnetic disturbance
// rejection", Information Fusion 91, 2023): the field's norm and dip are compared with a
// learned reference; a sample off it is disturbed and does not correct the heading (the
// gyro bridges), for at most max_rejection_time_s, after which the correction resumes at a
// reduced gain. A new field that stays consistent (norm and dip) while the body turns
// for new_time_s replaces the reference (a magnet fixed to the board, a new place); the
// first reference, new_first_time_s of a steady field, also at rest (first_at_rest).
//
// Frames: body FRD, earth NED, field in µT, body frame. Params, State and
// Coefficients are plain structs; no step allocates or does I/O.
#include <Eigen/Geometry>

#include "attitude/types.hpp"

namespace att {

struct HeadingParams {
  double tau_s = 14.0;           // heading correction time constant, s; <= 0: the field is not used
  double declination_deg = 0.0;  // magnetic declination at the site, east positive, deg
  // Disturbance rejection (all below); false: every sample corrects at the full gain.
  bool disturbance_rejection = true;
  double norm_th = 0.1;            // disturbed when | |m| - ref | > norm_th * ref (relative)
  double dip_th_deg = 10.0;        // ... or | dip - ref dip | > this, deg
  double current_tau_s = 0.05;     // low-pass of norm and dip before the test, s (<= 0: none)
  double ref_tau_s = 20.0;         // how fast the reference follows an undisturbed field, s
  double min_undisturbed_s = 0.5;  // undisturbed this long before the reference follows, s
  double max_rejection_s = 60.0;   // longest rejection; after it: the gain / rejection_factor
  double rejection_factor = 2.0;   // gain divisor after max_rejection_s; also how much faster
                                   // the rejection time is paid back while undisturbed
  double new_time_s = 20.0;        // a consistent new field while turning this long replaces
                                   // the reference, s
  double new_first_time_s = 5.0;   // ... the first time (no reference yet), s
  double new_min_gyro_dps = 20.0;  // turning: the low-passed rate at least this, deg/s
  // The first reference may be learned at rest: a vehicle switched on standing still has
  // no other field to go by (VQF waits for turning). Later ones only while turning.
  bool first_at_rest = true;
  double gyro_lp_tau_s = 0.5;  // low-pass of the rate for that test, s
  double timeout_s = 1.0;      // no field sample this long: the heading is unreferenced again, s
};

// Everything the stage remembers between samples.
struct HeadingState {
  double delta_rad = 0.0;  // heading correction, a turn about NED down, (-pi, pi]
  double k_init = 1.0;     // the 1/N floor on the gain at start-up; 0 once past tau_s
  bool started = false;    // a field sample was used (t_last_s is valid)
  double t_last_s = 0.0;   // time of the last field sample, s
  bool corrected = false;  // the last sample moved the heading (gain > 0)
  // Disturbance rejection.
  bool disturbed = true;               // the field is off the reference (none yet)
  double norm_uT = 0.0;                // low-passed |m|, µT
  double dip_rad = 0.0;                // low-passed dip (down positive), rad
  Vec3 norm_dip_lp_x1 = Vec3::Zero();  // low-pass history (norm, dip, unused)
  Vec3 norm_dip_lp_x2 = Vec3::Zero();
  Vec3 norm_dip_lp_y1 = Vec3::Zero();
  Vec3 norm_dip_lp_y2 = Vec3::Zero();
  double ref_norm_uT = 0.0;         // reference norm, µT (0: none yet)
  double ref_dip_rad = 0.0;         // reference dip, rad
  double undisturbed_s = 0.0;       // how long the field has matched the reference, s
  double reject_s = 0.0;            // rejection time spent (paid back while undisturbed)
  double candidate_norm_uT = -1.0;  // a new field being watched (< 0: none)
  double candidate_dip_rad = 0.0;
  double candidate_s = 0.0;              // how long it has held while turning, s
  double gyro_lp_dps = 0.0;              // low-passed |rate|, deg/s
  std::uint64_t references_learned = 0;  // times a new field became the reference
};

// Derived from the params and one field-sample interval.
struct HeadingCoefficients {
  double dt_s = -1.0;  // the interval they were derived for, s (-1: none yet)
  double k = 0.0;      // 1 - exp(-dt / tau_s)
  double k_ref = 0.0;  // 1 - exp(-dt / ref_tau_s)
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;  // norm/dip low-pass
};

// What one field sample did.
struct HeadingStep {
  double disagreement_rad = 0.0;  // heading the field asked for minus delta, wrapped
  double gain = 0.0;              // the gain applied to it
  bool disturbed = false;
};

class HeadingCorrection {
 public:
  explicit HeadingCorrection(const HeadingParams& params = HeadingParams{});
  void set_params(const HeadingParams& params);
  const HeadingParams& params() const { return params_; }
  void reset();

  // The body rate (deg/s, bias removed) of each gyro step over dt_s: low-passed for the
  // new-field test.
  void update_gyro(const Vec3& rate_dps, double dt_s);
  // That low-pass at steady state on one rate (deg/s): where it starts when the gyro steps
  // before the first field sample were not fed to it.
  void start_gyro(const Vec3& rate_dps) { state_.gyro_lp_dps = rate_dps.norm(); }
  // One field sample (body frame, µT, time t_s) against q_pre (body -> NED before the
  // heading correction, the mode's estimate at that time).
  HeadingStep update(const Eigen::Quaterniond& q_pre, const Vec3& mag_body_uT, double t_s);

  // Rz(delta) q_pre: the estimate with the heading the field gives.
  Eigen::Quaterniond apply(const Eigen::Quaterniond& q_pre) const;
  // The heading follows the field: a sample within timeout_s of t_s moved it.
  bool referenced(double t_s) const;
  const HeadingState& state() const { return state_; }
  void set_state(const HeadingState& s) { state_ = s; }

  static HeadingCoefficients make_coefficients(const HeadingParams& params, double dt_s);

 private:
  void track_disturbance(double norm_uT, double dip_rad, double dt_s, const HeadingCoefficients& c);
  double gain(double dt_s, const HeadingCoefficients& c);

  HeadingParams params_;
  HeadingState state_;
  HeadingCoefficients coeffs_;
};

}  // namespace att
