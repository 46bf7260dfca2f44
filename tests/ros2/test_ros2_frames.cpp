// SPDX-License-Identifier: MIT
// The ROS frame conversions (REP 103: world ENU, body FLU) against closed forms derived
// here from the axis maps, not from the code under test.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "attitude/flags.hpp"
#include "drivers/sensor_flags.hpp"
#include "ros2_frames.hpp"
#include "ros2_sender.hpp"

namespace att::io {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Quaternions (x, y, z, w) of our own, for the expectations.
using Q = std::array<double, 4>;
Q axis_angle(double ax, double ay, double az, double angle) {
  const double s = std::sin(angle / 2);
  return {ax * s, ay * s, az * s, std::cos(angle / 2)};
}
Q mul(const Q& a, const Q& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}
// ZYX Euler (yaw about z, then pitch about y, then roll about x) of a frame's own axes.
Q zyx(double roll, double pitch, double yaw) {
  return mul(mul(axis_angle(0, 0, 1, yaw), axis_angle(0, 1, 0, pitch)), axis_angle(1, 0, 0, roll));
}
// Ours in w, x, y, z.
std::array<double, 4> wxyz(const Q& q) { return {q[3], q[0], q[1], q[2]}; }

void expect_same_rotation(const Q& got, const Q& want) {
  const double dot = got[0] * want[0] + got[1] * want[1] + got[2] * want[2] + got[3] * want[3];
  EXPECT_NEAR(std::fabs(dot), 1.0, 1e-12)
      << got[0] << " " << got[1] << " " << got[2] << " " << got[3];
}

TEST(Ros2Frames, LevelFacingNorthIsYaw90InEnu) {
  // GIVEN body FRD on NED (identity): forward is north, which is ENU's +y.
  const Q q = ros2::orientation_enu_flu({1, 0, 0, 0});
  // THEN a +90 deg turn about ENU up takes FLU forward (x) to north.
  expect_same_rotation(q, {0, 0, std::sqrt(0.5), std::sqrt(0.5)});
}

TEST(Ros2Frames, FacingEastIsTheEnuIdentity) {
  const Q q = ros2::orientation_enu_flu(wxyz(zyx(0, 0, 90 * kDeg)));
  expect_same_rotation(q, {0, 0, 0, 1});
}

// Roll keeps its sign (x is forward in both bodies), pitch and yaw flip (FLU's y and z
// are FRD's -y and -z), and ENU's yaw is measured from east: yaw_enu = 90 deg - yaw_ned.
TEST(Ros2Frames, EulerAnglesMapAsRep103Says) {
  const double cases[][3] = {{25, -12, 0}, {25, -12, 40}, {-170, 80, -135}, {3, 0, 179}};
  for (const auto& c : cases) {
    const double r = c[0] * kDeg, p = c[1] * kDeg, y = c[2] * kDeg;
    const Q got = ros2::orientation_enu_flu(wxyz(zyx(r, p, y)));
    expect_same_rotation(got, zyx(r, -p, M_PI / 2 - y));
  }
}

TEST(Ros2Frames, WorldUpInTheBodyAtRollAndPitch) {
  // Specific force at rest is +g along world up. In FRD world down is
  // (-sin p, sin r cos p, cos r cos p), so up in FLU is (sin p, sin r cos p, cos r cos p).
  const double r = 25 * kDeg, p = -12 * kDeg;
  const Q q = ros2::orientation_enu_flu(wxyz(zyx(r, p, 0.3)));
  const double x = q[0], yq = q[1], z = q[2], w = q[3];
  // Third row of R(q): ENU z in body coordinates.
  const double up[3] = {2 * (x * z - w * yq), 2 * (yq * z + w * x), 1 - 2 * (x * x + yq * yq)};
  EXPECT_NEAR(up[0], std::sin(p), 1e-12);
  EXPECT_NEAR(up[1], std::sin(r) * std::cos(p), 1e-12);
  EXPECT_NEAR(up[2], std::cos(r) * std::cos(p), 1e-12);
}

TEST(Ros2Frames, BodyVectorsFlipYAndZ) {
  const auto v = ros2::frd_to_flu({1.0, 2.0, -3.0});
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[1], -2.0);
  EXPECT_EQ(v[2], 3.0);
}

TEST(Ros2Frames, OrientationCovarianceIsTheSquaredSigmaInRad2) {
  const auto c = ros2::orientation_covariance_rad2({1.0, 2.0, 30.0});
  const double want[9] = {std::pow(1 * kDeg, 2), 0, 0, 0, std::pow(2 * kDeg, 2), 0, 0, 0,
                          std::pow(30 * kDeg, 2)};
  for (std::size_t i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(c[i], want[i]) << i;
}

TEST(Ros2Frames, TimeSplitsIntoSecondsAndNanoseconds) {
  const ros2::RosTime a = ros2::ros_time(1'700'000'000'250'000'000);
  EXPECT_EQ(a.sec, 1'700'000'000);
  EXPECT_EQ(a.nanosec, 250'000'000u);
  const ros2::RosTime b = ros2::ros_time(-500'000'000);  // 0.5 s before 1970
  EXPECT_EQ(b.sec, -1);
  EXPECT_EQ(b.nanosec, 500'000'000u);
}

TEST(Ros2Frames, DiagnosticLevelsOfTheFlags) {
  using ros2::DiagLevel;
  EXPECT_EQ(ros2::diag_level(kFlagYawUnreferenced | kFlagNoTempcal | kFlagAtRest, true),
            DiagLevel::ok);
  EXPECT_EQ(ros2::diag_level(kFlagAccelRejected, true), DiagLevel::warn);
  EXPECT_EQ(ros2::diag_level(kFlagMagDisturbed, true), DiagLevel::warn);
  EXPECT_EQ(ros2::diag_level(kFlagSensorFault | kFlagStale, true), DiagLevel::error);
  EXPECT_EQ(ros2::diag_level(kFlagStuckData, true), DiagLevel::error);
  EXPECT_EQ(ros2::diag_level(kFlagInitializing, true), DiagLevel::stale);
  EXPECT_EQ(ros2::diag_level(0, false), DiagLevel::stale);
}

TEST(Ros2Names, TopicsAreTheRmwMangling) {
  EXPECT_EQ(ros2_dds_topic("", "imu/data"), "rt/imu/data");
  EXPECT_EQ(ros2_dds_topic("/", "imu/data"), "rt/imu/data");
  EXPECT_EQ(ros2_dds_topic("robot1", "imu/data"), "rt/robot1/imu/data");
  EXPECT_EQ(ros2_dds_topic("/fleet/r_1/", "diagnostics"), "rt/fleet/r_1/diagnostics");
}

TEST(Ros2Names, NamespacesFollowRosNameRules) {
  EXPECT_EQ(ros2_namespace_error(""), "");
  EXPECT_EQ(ros2_namespace_error("/fleet/robot_1"), "");
  EXPECT_NE(ros2_namespace_error("1robot"), "");
  EXPECT_NE(ros2_namespace_error("a//b"), "");
  EXPECT_NE(ros2_namespace_error("a-b"), "");
  EXPECT_NE(ros2_namespace_error("//"), "");
}

}  // namespace
}  // namespace att::io
