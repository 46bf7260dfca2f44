// SPDX-License-Identifier: MIT
// MavlinkSender's frames read back by a decoder written here from MAVLink's common.xml
// (field order, types, CRC_EXTRA), not from our encoder: the health bits of HEARTBEAT and
// SYS_STATUS after a fault or stuck sample, and the values of ATTITUDE and
// ATTITUDE_QUATERNION for a known attitude turning at a known rate. The C++ suite does
// not depend on the npm decoder being installable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "euler_quat.hpp"
#include "flag_names.hpp"
#include "mavlink_sender.hpp"
#include "snapshot_sample.hpp"

namespace io = att::io;

namespace {

using att::test::sample;
using Frame = std::vector<std::uint8_t>;

struct CaptureUdp final : io::UdpSocketOps {
  std::vector<Frame> sent;
  int open(const std::string&) override { return 5; }
  int send(int, const std::uint8_t* d, std::size_t n) override {
    sent.emplace_back(d, d + n);
    return 0;
  }
  void close(int) override {}
};

// --- An independent MAVLink 2 reader (common.xml, MAVLink 2 serialization docs) ---

// CRC-16/MCRF4XX, bit by bit: poly 0x1021 reflected (0x8408), init 0xFFFF.
std::uint16_t crc16_mcrf4xx(const std::uint8_t* d, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= d[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1) ? (crc >> 1) ^ 0x8408 : crc >> 1;
  }
  return crc;
}

struct Message {
  std::uint32_t msgid = 0;
  std::vector<std::uint8_t> payload;  // zero-filled to the message's full length
  bool crc_ok = false;
};

// Frame: 0xFD, len, incompat, compat, seq, sysid, compid, msgid (3 bytes LE), payload,
// CRC (LE) over bytes 1 .. 9 + len and then CRC_EXTRA.
Message read_frame(const Frame& f, std::size_t full_len, std::uint8_t crc_extra) {
  Message m;
  if (f.size() < 12 || f[0] != 0xFD) return m;
  const std::size_t len = f[1];
  if (f.size() != 12 + len) return m;
  m.msgid = f[7] | f[8] << 8 | f[9] << 16;
  std::uint16_t crc = crc16_mcrf4xx(f.data() + 1, 9 + len, 0xFFFF);
  crc = crc16_mcrf4xx(&crc_extra, 1, crc);
  m.crc_ok = crc == (f[10 + len] | f[11 + len] << 8);
  m.payload.assign(full_len, 0);
  std::memcpy(m.payload.data(), f.data() + 10, std::min(len, full_len));
  return m;
}

std::uint32_t u32_at(const Message& m, std::size_t at) {
  return static_cast<std::uint32_t>(m.payload[at] | m.payload[at + 1] << 8 |
                                    m.payload[at + 2] << 16 |
                                    static_cast<std::uint32_t>(m.payload[at + 3]) << 24);
}
float f32_at(const Message& m, std::size_t at) {
  const std::uint32_t bits = u32_at(m, at);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// common.xml: msgid, CRC_EXTRA and the payload's full length in wire order.
// HEARTBEAT #0: custom_mode u32, type, autopilot, base_mode, system_status, mavlink_version.
constexpr std::uint8_t kHeartbeatCrc = 50;
constexpr std::size_t kHeartbeatLen = 9, kHeartbeatStatusAt = 7;
// SYS_STATUS #1: present u32, enabled u32, health u32, then u16s and i8, then the
// *_extended u32 extensions.
constexpr std::uint8_t kSysStatusCrc = 124;
constexpr std::size_t kSysStatusLen = 43, kHealthAt = 8;
// ATTITUDE #30: time_boot_ms u32, roll, pitch, yaw, rollspeed, pitchspeed, yawspeed (float).
constexpr std::uint8_t kAttitudeCrc = 39;
constexpr std::size_t kAttitudeLen = 28;
// ATTITUDE_QUATERNION #31: time_boot_ms u32, q1..q4, rollspeed, pitchspeed, yawspeed
// (float), extension repr_offset_q float[4].
constexpr std::uint8_t kQuaternionCrc = 246;
constexpr std::size_t kQuaternionLen = 48;

// MAV_STATE and MAV_SYS_STATUS_SENSOR values from common.xml / minimal.xml.
constexpr int kMavStateActive = 4, kMavStateCritical = 5;
constexpr std::uint32_t kGyro = 1, kAccel = 2;

io::MavlinkSenderParams periodic_only() {
  io::MavlinkSenderParams p;
  p.attitude_rate_hz = p.attitude_quaternion_rate_hz = p.highres_imu_rate_hz = 0;
  return p;
}

// The HEARTBEAT status and SYS_STATUS health one poll sends after a fresh sample with flags.
struct Health {
  int system_status = -1;
  std::uint32_t sensors_health = 0xFFFFFFFF;
};
Health health_after(std::uint32_t flags) {
  CaptureUdp udp;
  io::MavlinkSender s(periodic_only(), {}, &udp);
  s.on_sample(sample(1, 10.0, flags));
  s.poll(10.0);  // the sample is fresh: only the flags can make it unhealthy
  Health h;
  for (const Frame& f : udp.sent) {
    const std::uint32_t id = f.size() > 9 ? f[7] | f[8] << 8 | f[9] << 16 : 0xFFFFFF;
    if (id == 0) {
      const Message m = read_frame(f, kHeartbeatLen, kHeartbeatCrc);
      EXPECT_TRUE(m.crc_ok);
      h.system_status = m.payload[kHeartbeatStatusAt];
    } else if (id == 1) {
      const Message m = read_frame(f, kSysStatusLen, kSysStatusCrc);
      EXPECT_TRUE(m.crc_ok);
      h.sensors_health = u32_at(m, kHealthAt);
    }
  }
  return h;
}

}  // namespace

// common.xml: in onboard_control_sensors_health "a value of 0: error. Value of 1: healthy";
// MAV_STATE_CRITICAL: "the system is in a non-normal flight mode ... it can however still
// navigate" is what a failing sensor that still publishes gets. A healthy sample first,
// so a test that always said "unhealthy" fails too.
TEST(MavlinkHealth, AFreshSampleIsActiveWithGyroAndAccelHealthy) {
  const Health h = health_after(0);
  EXPECT_EQ(h.system_status, kMavStateActive);
  EXPECT_EQ(h.sensors_health, kGyro | kAccel);
}

TEST(MavlinkHealth, ASensorFaultClearsTheGyroAndAccelHealthBitsAndIsCritical) {
  const Health h = health_after(att::kFlagSensorFault);
  EXPECT_EQ(h.system_status, kMavStateCritical);
  EXPECT_EQ(h.sensors_health & (kGyro | kAccel), 0u);
}

TEST(MavlinkHealth, StuckDataClearsTheGyroAndAccelHealthBitsAndIsCritical) {
  // Stuck data is a sensor giving the same bytes: no measurement, as bad as a fault.
  const Health h = health_after(att::kFlagStuckData);
  EXPECT_EQ(h.system_status, kMavStateCritical);
  EXPECT_EQ(h.sensors_health & (kGyro | kAccel), 0u);
}

// A known attitude turning at a known rate: roll 20, pitch -10, yaw 135 deg, body rates
// p, q, r = 12, -7.5, 30 deg/s. ATTITUDE carries the Euler angles and the rates in rad
// and rad/s, ATTITUDE_QUATERNION the quaternion (w, x, y, z) body -> NED and the same
// rates; time_boot_ms the sample time in ms.
TEST(MavlinkValues, AttitudeAndQuaternionCarryTheAttitudeAndTheTurnRate) {
  constexpr double kRad = std::numbers::pi / 180.0;
  const double roll = 20.0, pitch = -10.0, yaw = 135.0;
  const std::array<double, 3> rate_dps{12.0, -7.5, 30.0};
  const auto q = att::test::quat_from_euler_deg(roll, pitch, yaw);
  CaptureUdp udp;
  io::MavlinkSenderParams p;
  p.heartbeat_rate_hz = p.sys_status_rate_hz = p.highres_imu_rate_hz = p.vibration_rate_hz = 0;
  p.attitude_rate_hz = p.attitude_quaternion_rate_hz = 200;
  io::MavlinkSender s(p, {}, &udp);
  s.poll(0.0);
  io::AttitudeSnapshot snap = sample(1, 12.3456);
  snap.q_nb = q;
  snap.rate_dps = rate_dps;
  s.on_sample(snap);
  ASSERT_EQ(udp.sent.size(), 2u);
  // float has a 24-bit mantissa: 6e-8 relative; angles up to pi, rates up to 0.6 rad/s.
  const double tol = 1e-6;
  const Message a = read_frame(udp.sent[0], kAttitudeLen, kAttitudeCrc);
  ASSERT_EQ(a.msgid, 30u);
  EXPECT_TRUE(a.crc_ok);
  EXPECT_EQ(u32_at(a, 0), 12346u);  // 12.3456 s, to the nearest ms
  EXPECT_NEAR(f32_at(a, 4), roll * kRad, tol);
  EXPECT_NEAR(f32_at(a, 8), pitch * kRad, tol);
  EXPECT_NEAR(f32_at(a, 12), yaw * kRad, tol);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(f32_at(a, 16 + 4 * i), rate_dps[i] * kRad, tol) << i;

  const Message m = read_frame(udp.sent[1], kQuaternionLen, kQuaternionCrc);
  ASSERT_EQ(m.msgid, 31u);
  EXPECT_TRUE(m.crc_ok);
  EXPECT_EQ(u32_at(m, 0), 12346u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(f32_at(m, 4 + 4 * i), q[i], tol) << "q" << i + 1;
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(f32_at(m, 20 + 4 * i), rate_dps[i] * kRad, tol) << i;
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(f32_at(m, 32 + 4 * i), 0.0f);  // no offset
}
