// SPDX-License-Identifier: MIT
#pragma once
// Mounting rotation from the chip frame to the vehicle body frame (FRD: x forward,
// y right, z down). v_body = R * v_chip.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "attitude/types.hpp"

namespace att {

// The installation's level trim ([level] of the calibration file, `attitudectl level`):
// the tilt the mounted sensor shows with the vehicle standing level, taken out after the
// mounting rotation, v_vehicle = Ry(pitch_deg) Rx(roll_deg) v_body. No yaw: a level
// vehicle says nothing about heading.
struct LevelTrim {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  Eigen::Matrix3d matrix() const;  // Ry(pitch_deg) Rx(roll_deg)
};
// Beyond this the sensor sits tilted on purpose: sensor.rotation, not a trim.
inline constexpr double kLevelTrimMax_deg = 20.0;
// The trim that levels a body whose mean specific force at rest is f_body (FRD, g; it
// reads (0, 0, -1) on a level body): roll = atan2(-f_y, -f_z), pitch = atan2(f_x,
// hypot(f_y, f_z)). Zero trim for a zero vector.
LevelTrim level_trim_from_accel(const Vec3& f_body);

class Mounting {
 public:
  Mounting();  // default: "roll180" (board flat, chip X forward, chip Z up)

  // One of the 24 axis-aligned rotations by name, see rotation_names().
  // A name is "<base>" or "<base>_yaw<90|180|270>" with base in
  // {none, roll90, roll180, roll270, pitch90, pitch270}, and "yaw90" etc. for base none.
  // R = R_base * Rz(yaw): the chip is first turned about its own z, then by base.
  static std::optional<Mounting> from_name(std::string_view name, std::string* error);
  // A 3x3 matrix, row-major; must be a proper rotation (R^T R = I within 1e-6, det +1).
  static std::optional<Mounting> from_matrix(const Eigen::Matrix3d& r, std::string* error);
  static std::vector<std::string> rotation_names();

  const Eigen::Matrix3d& matrix() const { return r_body_chip_; }
  // This mounting followed by the level trim: chip -> vehicle.
  Mounting trimmed(const LevelTrim& trim) const { return Mounting(trim.matrix() * r_body_chip_); }
  Vec3 apply(const Vec3& v_chip) const { return r_body_chip_ * v_chip; }

 private:
  explicit Mounting(const Eigen::Matrix3d& r) : r_body_chip_(r) {}
  Eigen::Matrix3d r_body_chip_;
};

}  // namespace att
