// SPDX-License-Identifier: MIT
#pragma once
// Replay CSV format: header t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c (MPU-6050 chip
// frame), optionally followed by mx_uT,my_uT,mz_uT: the magnetometer's field in the
// MPU-6050 chip frame (after the [mag] rotation from the magnetometer's own axes, before
// the [mag] calibration of the calibration file), µT. The magnetometer samples slower than
// the IMU: a row without a mag sample leaves the three cells empty ("...,25.5,,,").
#include <cstdio>
#include <optional>
#include <string>

#include "attitude/types.hpp"

namespace att {

// Rows are errors naming the line when a field is not a finite decimal number (no hex),
// when t_s does not increase (a row out of order or duplicated), when a gyro axis reads
// beyond kMaxPlausibleGyro_dps, an accel axis beyond kMaxPlausibleAccel_g, temp_c outside
// kMinPlausibleTemp_c .. kMaxPlausibleTemp_c, when only some of the mag cells are empty, or when a
// mag axis reads beyond kMaxPlausibleMag_uT.
class RawCsvReader {
 public:
  // `name` is used in errors ("file:line: ..."). Reads from `in` (not owned).
  RawCsvReader(std::FILE* in, std::string name);
  // Next sample; false at end of input or on error (check error()). The mag columns,
  // when the file has them, are read and dropped.
  bool next(ImuSample* out);
  // Next sample and the row's mag sample (dated t_s), nullopt when the file has no mag
  // columns or the row's mag cells are empty.
  bool next(ImuSample* out, std::optional<MagSample>* mag);
  // The header read had the mag columns (false before the first next()).
  bool mag_columns() const { return mag_columns_; }
  const std::string& error() const { return error_; }
  std::size_t line() const { return line_; }

 private:
  std::string implausible(const ImuSample& s, const std::optional<MagSample>& m) const;
  std::FILE* in_;
  std::string name_;
  std::string error_;
  std::size_t line_ = 0;
  bool header_done_ = false;
  bool mag_columns_ = false;
  double prev_t_s_ = 0.0;      // t_s of the previous row, s
  std::size_t prev_line_ = 0;  // its line, 0 = none yet
  std::string buf_;
};

// Parse one data row (no newline) of the 8 IMU columns. Returns an error message or empty.
std::string parse_raw_csv_row(std::string_view row, ImuSample* out);
// The same with the 3 mag columns after them when mag_columns: *mag is the field (dated
// t_s), or nullopt when all three cells are empty.
std::string parse_raw_csv_row(std::string_view row, bool mag_columns, ImuSample* out,
                              std::optional<MagSample>* mag);
// Twice the largest MPU-6050 gyro full scale (2000 deg/s): no chip reading, and no
// plausible recording, goes beyond it.
inline constexpr double kMaxPlausibleGyro_dps = 4000.0;
// Twice the MPU-6050's largest accel full scale (+-16 g), per axis.
inline constexpr double kMaxPlausibleAccel_g = 32.0;
// The chip's operating range is -40 .. 85 degC and its storage range -40 .. 125 degC
// (PS-MPU-6000A-00 6.1, 6.4, 7.1): a calibration sweep may go past 85 (the seed's went to
// 100), none past 125; 10 degC below -40 for the sensor's offset. Outside that, no chip
// reading and no plausible recording.
inline constexpr double kMinPlausibleTemp_c = -50.0;
inline constexpr double kMaxPlausibleTemp_c = 125.0;
// Twice the field range of the HMC5883L and QMC5883L (+-8 G = 800 µT), per axis.
inline constexpr double kMaxPlausibleMag_uT = 1600.0;
inline constexpr const char* kRawCsvHeader = "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c";
inline constexpr const char* kRawCsvMagHeader =
    "t_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,temp_c,mx_uT,my_uT,mz_uT";

}  // namespace att
