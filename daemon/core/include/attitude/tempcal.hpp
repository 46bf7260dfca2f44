// SPDX-License-Identifier: MIT
#pragma once
// Gyro zero-rate drift over temperature: per chip axis, b(T) = c0 + c1 T + c2 T^2 + c3 T^3
// (deg/s, T in degC), clamped to the calibrated range [t_min, t_max] (PX4 style).
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "attitude/accel_cal.hpp"
#include "attitude/mag_cal.hpp"
#include "attitude/mounting.hpp"
#include "attitude/types.hpp"

namespace att {

struct AxisTempcal {
  std::vector<double> poly;  // c0..cN, deg/s and degC; N <= 3
  double t_min_c = 0.0;      // calibrated range, degC
  double t_max_c = 0.0;
  double residual_dps = 0.0;  // RMS residual of the fit it came from, deg/s (0: not given)
};

// One unit's calibration file ([tempcal] file): gyro drift over temperature and the
// accelerometer's offset and scale, both on the chip axes.
struct Tempcal {
  std::array<std::optional<AxisTempcal>, 3> gyro;  // chip x, y, z; empty = no compensation
  std::optional<AccelCal> accel;                   // [accel]; empty = accel as read
  std::optional<LevelTrim> level;                  // [level]; empty = the mounting alone
  std::optional<MagCal> mag;                       // [mag]; empty = the field as read
  bool any() const { return gyro[0] || gyro[1] || gyro[2]; }  // gyro drift compensated
  bool empty() const { return !any() && !accel && !level && !mag; }
};

// b(T) with T clamped to [t_min, t_max]; *clamped set when T was outside.
double eval_bias_dps(const AxisTempcal& axis, double temp_c, bool* clamped);

// Where b(T) is unusable on the calibrated range [t_min, t_max]: not finite, or |b|
// beyond limit_dps (a zero-rate offset beyond the gyro's full scale is no offset the chip
// can have). Checked at the ends, at the real roots of b'(T) inside the range (where a
// polynomial of order <= 3 has its extremes) and every 0.5 degC between (where Horner's
// partial sums could overflow even when b does not); the lowest failing temperature wins.
struct TempcalViolation {
  double temp_c = 0.0;    // where it fails, degC
  double bias_dps = 0.0;  // b(temp_c), deg/s (inf or NaN when not finite)
};
std::optional<TempcalViolation> find_implausible_bias(const AxisTempcal& axis, double limit_dps);

struct CompensationResult {
  Vec3 gyro_dps;         // compensated rate, chip frame
  Vec3 bias_dps;         // bias that was subtracted
  bool clamped = false;  // some axis had T outside its range
};

// omega = omega_raw - b(T), chip frame, before the mounting rotation.
CompensationResult compensate(const Tempcal& cal, const Vec3& gyro_raw_dps, double temp_c);

// Least-squares polynomial fit of bias samples against temperature.
struct PolyFit {
  std::vector<double> poly;   // c0..c_order
  double residual_rms = 0.0;  // deg/s
  double t_min_c = 0.0;       // temperature range covered by the samples
  double t_max_c = 0.0;
  std::size_t n = 0;
};
// Fails (nullopt, *error set) with fewer than order+1 distinct temperatures,
// order outside 0..3, or non-finite input.
std::optional<PolyFit> fit_poly(std::span<const double> temp_c, std::span<const double> bias_dps,
                                int order, std::string* error);

}  // namespace att
