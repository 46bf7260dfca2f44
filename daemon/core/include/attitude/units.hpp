// SPDX-License-Identifier: MIT
#pragma once
// Units and the conversions between forms, each defined once. A value changes form at
// the edge where a protocol demands it (CAN and the socket publish degrees, MAVLink
// radians, J1939 m/s^2), from the core's own: quaternions and rad inside, deg/s and g
// at the sensor.
#include <array>
#include <numbers>

#include <Eigen/Geometry>

#include "attitude/types.hpp"

namespace att {

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Standard gravity g0 (3rd CGPM, 1901), m/s^2 per g: the accelerometer's g to the m/s^2
// of MAVLink and J1939.
inline constexpr double kStandardGravity = 9.80665;

// ZYX Euler angles in degrees, for the outputs that publish angles (euler_deg in
// rotation.hpp). The filters never compute them.
struct EulerDeg {
  double roll_deg = 0.0;   // right side down positive, (-180, 180]
  double pitch_deg = 0.0;  // nose up positive, [-90, 90]
  double yaw_deg = 0.0;    // clockwise from above positive, (-180, 180], unreferenced
};

// Eigen to the plain arrays of the hand-off (io/snapshot.hpp) and back.
inline std::array<double, 3> to_array(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
// w, x, y, z.
inline std::array<double, 4> to_array(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
inline Eigen::Quaterniond to_quaternion(const std::array<double, 4>& wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

}  // namespace att
