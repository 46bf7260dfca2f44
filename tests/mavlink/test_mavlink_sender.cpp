// SPDX-License-Identifier: MIT
// MavlinkSender: rates, health in HEARTBEAT/SYS_STATUS, sequence, and socket faults,
// with an injected socket and with the kernel's own UDP (ICMP port unreachable).
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <vector>

#include "flag_names.hpp"
#include "frame_decode.hpp"
#include "json_encode.hpp"
#include "mavlink_sender.hpp"
#include "snapshot_sample.hpp"

namespace io = att::io;
namespace mav = att::io::mavlink;

namespace {

using att::test::sample;

struct FakeUdp final : io::UdpSocketOps {
  int open_result = 5;
  int send_result = 0;
  std::vector<std::vector<std::uint8_t>> sent;
  int open(const std::string&) override { return open_result; }
  int send(int, const std::uint8_t* d, std::size_t n) override {
    if (send_result == 0) sent.emplace_back(d, d + n);
    return send_result;
  }
  void close(int) override {}
  std::vector<std::uint32_t> msgids() const {
    std::vector<std::uint32_t> ids;
    for (const auto& f : sent) ids.push_back(f[7] | f[8] << 8 | f[9] << 16);
    return ids;
  }
};

io::MavlinkSenderParams only_periodic() {
  io::MavlinkSenderParams p;
  p.attitude_rate_hz = p.attitude_quaternion_rate_hz = p.highres_imu_rate_hz = 0;
  p.vibration_rate_hz = 0;
  return p;
}

// HEARTBEAT's system_status is payload byte 7 (after custom_mode u32, type, autopilot,
// base_mode): frame offset 10 + 7.
int heartbeat_status(const std::vector<std::uint8_t>& f) { return f[17]; }

}  // namespace

TEST(MavlinkSender, SampleGatedMessagesFollowTheirRatesOnSampleTime) {
  FakeUdp udp;
  io::MavlinkSenderParams p;
  p.heartbeat_rate_hz = p.sys_status_rate_hz = 0;
  p.attitude_rate_hz = 50;
  p.attitude_quaternion_rate_hz = 10;
  p.highres_imu_rate_hz = 0;
  p.vibration_rate_hz = 2;
  io::MavlinkSender s(p, {}, &udp);
  s.poll(0.0);
  for (int i = 0; i < 200; ++i)
    s.on_sample(sample(static_cast<std::uint64_t>(i + 1), 1.0 + 0.005 * i));
  int att = 0, quat = 0, vib = 0, other = 0;
  for (auto id : udp.msgids()) (id == 30 ? att : id == 31 ? quat : id == 241 ? vib : other)++;
  // 1 s of a 200 Hz stream: 50, 10 and 2 messages.
  EXPECT_EQ(att, 50);
  EXPECT_EQ(quat, 10);
  EXPECT_EQ(vib, 2);
  EXPECT_EQ(other, 0);
}

TEST(MavlinkSender, HeartbeatSaysCriticalWhileTheSensorFailsOrIsSilent) {
  FakeUdp udp;
  io::MavlinkSender s(only_periodic(), {}, &udp);
  s.on_sample(sample(1, 10.0));
  s.poll(10.0);
  ASSERT_EQ(udp.msgids().at(0), 0u);
  EXPECT_EQ(heartbeat_status(udp.sent.at(0)), mav::kMavStateActive);
  s.on_sample(sample(2, 10.5, att::kFlagSensorFault));
  s.poll(11.0);
  EXPECT_EQ(heartbeat_status(udp.sent.at(2)), mav::kMavStateCritical);
  // No sample for 1.2 s (more than stale_after_s): critical, and SYS_STATUS unhealthy.
  s.on_sample(sample(3, 11.8));
  s.poll(12.0);
  EXPECT_EQ(heartbeat_status(udp.sent.at(4)), mav::kMavStateActive);
  s.poll(13.01);
  EXPECT_EQ(heartbeat_status(udp.sent.at(6)), mav::kMavStateCritical);
  const auto& st = udp.sent.at(7);
  ASSERT_EQ(st[7], 1);                                              // SYS_STATUS
  EXPECT_EQ(st[10] & 7, mav::kSensor3dGyro | mav::kSensor3dAccel);  // present: no mag
  EXPECT_EQ(st[18], 0);                                             // health: none
}

TEST(MavlinkSender, AConfiguredMagnetometerIsPresentAndHealthyWhileItReferencesHeading) {
  // SYS_STATUS payload (MAVLink common.xml): present u32 at 0, enabled at 4, health at 8;
  // frame offset 10. MAV_SYS_STATUS_SENSOR_3D_MAG = 4.
  FakeUdp udp;
  io::MavlinkSenderParams p = only_periodic();
  p.magnetometer = true;
  io::MavlinkSender s(p, {}, &udp);
  const auto u32 = [](const std::vector<std::uint8_t>& f, std::size_t at) {
    return static_cast<std::uint32_t>(f[at] | f[at + 1] << 8 | f[at + 2] << 16 | f[at + 3] << 24);
  };
  const std::uint32_t all = mav::kSensor3dGyro | mav::kSensor3dAccel | mav::kSensor3dMag;
  s.on_sample(sample(1, 10.0));
  s.poll(10.0);
  ASSERT_EQ(udp.msgids().at(1), 1u);
  EXPECT_EQ(u32(udp.sent.at(1), 10), all);  // present
  EXPECT_EQ(u32(udp.sent.at(1), 14), all);  // enabled
  EXPECT_EQ(u32(udp.sent.at(1), 18), all);  // healthy
  double t = 10.0;
  std::uint64_t seq = 1;
  const std::uint32_t off[] = {att::kFlagMagDisturbed, att::kFlagMagFault,
                               att::kFlagYawUnreferenced};
  for (const std::uint32_t flag : off) {
    t += 10.0;  // SYS_STATUS due again; the sample is fresh
    s.on_sample(sample(++seq, t, flag));
    udp.sent.clear();
    s.poll(t);
    ASSERT_EQ(udp.msgids().at(1), 1u);
    EXPECT_EQ(u32(udp.sent.at(1), 10), all) << flag;
    EXPECT_EQ(u32(udp.sent.at(1), 18), mav::kSensor3dGyro | mav::kSensor3dAccel) << flag;
  }
}

TEST(MavlinkSender, AStaleTickSendsNoAttitudeAndHeartbeatIsCriticalFromTheStart) {
  // The chip absent at start-up: every tick is stale (sensor_fault | stale), no sample
  // ever came. MAVLink's ATTITUDE has no validity bit: none is sent; HEARTBEAT keeps
  // coming, CRITICAL (not BOOT: the sensor has failed, it is not starting).
  FakeUdp udp;
  io::MavlinkSenderParams p;
  p.attitude_rate_hz = 200;
  p.attitude_quaternion_rate_hz = p.highres_imu_rate_hz = p.vibration_rate_hz = 0;
  io::MavlinkSender s(p, {}, &udp);
  const std::uint32_t stale = att::kFlagSensorFault | att::kFlagStale | att::kFlagInitializing;
  for (int i = 0; i < 10; ++i)
    s.on_sample(sample(static_cast<std::uint64_t>(i + 1), 1.0 + 0.005 * i, stale));
  s.poll(1.05);
  ASSERT_FALSE(udp.msgids().empty());
  for (auto id : udp.msgids()) EXPECT_NE(id, 30u) << "an ATTITUDE for a stale tick";
  ASSERT_EQ(udp.msgids().at(0), 0u);
  EXPECT_EQ(heartbeat_status(udp.sent.at(0)), mav::kMavStateCritical);
  // The first valid sample sends ATTITUDE again.
  s.on_sample(sample(11, 1.055));
  EXPECT_EQ(udp.msgids().back(), 30u);
}

TEST(MavlinkSender, RefusedDatagramsAreCountedAndDoNotAdvanceTheSequence) {
  FakeUdp udp;
  io::MavlinkSender s(only_periodic(), {}, &udp);
  s.poll(0.0);
  ASSERT_EQ(udp.sent.size(), 2u);
  udp.send_result = ECONNREFUSED;
  s.poll(1.0);
  EXPECT_EQ(s.counters().refused, 2u);
  udp.send_result = 0;
  s.poll(2.0);
  ASSERT_EQ(udp.sent.size(), 4u);
  EXPECT_EQ(udp.sent[2][4], 2);  // seq continues from the last datagram sent
  EXPECT_EQ(udp.sent[3][4], 3);
  EXPECT_EQ(s.counters().datagrams_sent, 4u);
}

TEST(MavlinkSender, ASocketThatCannotBeMadeIsRetriedAndCounted) {
  FakeUdp udp;
  udp.open_result = -EAFNOSUPPORT;
  io::MavlinkSender s(only_periodic(), {}, &udp);
  s.poll(0.0);
  EXPECT_FALSE(s.up());
  EXPECT_EQ(s.counters().open_failures, 1u);
  EXPECT_EQ(s.counters().dropped_down, 2u);
  s.poll(0.5);  // before retry_interval_s
  EXPECT_EQ(s.counters().open_failures, 1u);
  udp.open_result = 5;
  s.poll(1.0);
  EXPECT_TRUE(s.up());
}

TEST(MavlinkSender, KernelReportsAClosedPortAsRefusedWithoutBlocking) {
  // A UDP port on loopback that nobody listens on: bind one, read its number, close it.
  const int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(probe, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ASSERT_EQ(::getsockname(probe, reinterpret_cast<sockaddr*>(&a), &len), 0);
  ::close(probe);
  io::MavlinkSenderParams p = only_periodic();
  p.target = "127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  p.heartbeat_rate_hz = 1000;  // a datagram per poll below
  io::MavlinkSender s(p);
  for (int i = 0; i < 20; ++i) {
    s.poll(0.01 * i);
    usleep(1000);
  }
  EXPECT_TRUE(s.up());
  EXPECT_GE(s.counters().refused, 1u);
  EXPECT_EQ(s.counters().datagrams_sent + s.counters().refused, 20u + 1u);  // + 1 SYS_STATUS
}

TEST(MavlinkSender, SaturationMakesHeartbeatCriticalAndGyroAndAccelUnhealthy) {
  // Frames decoded by tests/mavlink/frame_decode.hpp (CRC and CRC_EXTRA from common.xml).
  // HEARTBEAT system_status at payload byte 7, MAV_STATE_ACTIVE 4, MAV_STATE_CRITICAL 5;
  // SYS_STATUS onboard_control_sensors_health u32 at byte 8, 3D gyro 1 | 3D accel 2:
  // a cleared bit means unhealthy.
  namespace dec = att::test::mavlink;
  FakeUdp udp;
  io::MavlinkSender s(only_periodic(), {}, &udp);
  const auto last = [&](std::uint32_t msgid) {
    for (auto it = udp.sent.rbegin(); it != udp.sent.rend(); ++it) {
      const auto f = dec::decode(*it);
      EXPECT_TRUE(f.has_value()) << "a frame that does not decode";
      if (f && f->msgid == msgid) return *f;
    }
    ADD_FAILURE() << "no message " << msgid;
    return dec::Frame{};
  };
  const struct {
    std::uint32_t flags;
    int state;
    std::uint32_t health;
  } steps[] = {{0, 4, 3u}, {att::kFlagSaturated, 5, 0u}, {0, 4, 3u}};
  double t = 10.0;
  std::uint64_t seq = 0;
  for (const auto& step : steps) {
    s.on_sample(sample(++seq, t, step.flags));
    s.poll(t);  // both periodic messages due (1 Hz, 1 s apart)
    EXPECT_EQ(last(0).u8(7), step.state) << "flags " << step.flags;
    EXPECT_EQ(last(1).u32(8) & 3u, step.health) << "flags " << step.flags;
    t += 1.0;
  }
}

TEST(MavlinkSender, ABroadcastTargetIsSentTo) {
  // 127.255.255.255 is loopback's broadcast address (a "broadcast" route of the local
  // table): without SO_BROADCAST the kernel refuses it with EACCES, like 255.255.255.255
  // or a subnet's broadcast on a real interface. A socket bound to INADDR_ANY gets it.
  const int rx = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(rx, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ASSERT_EQ(::getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len), 0);
  timeval tv{2, 0};
  ASSERT_EQ(::setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv), 0);
  io::MavlinkSenderParams p = only_periodic();
  p.target = "127.255.255.255:" + std::to_string(ntohs(a.sin_port));
  p.sys_status_rate_hz = 0;
  io::MavlinkSender s(p);
  s.poll(0.0);
  ASSERT_TRUE(s.up()) << att::io::errno_text(s.counters().last_errno);
  std::vector<std::uint8_t> buf(300);
  const ssize_t n = ::recv(rx, buf.data(), buf.size(), 0);
  ::close(rx);
  ASSERT_GT(n, 0) << "no datagram at the broadcast address's port";
  buf.resize(static_cast<std::size_t>(n));
  const auto f = att::test::mavlink::decode(buf);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->msgid, 0u);  // HEARTBEAT
}

TEST(MavlinkTarget, OnlyNumericHostAndAValidPortAreAccepted) {
  std::string e;
  EXPECT_TRUE(io::parse_udp_target("127.0.0.1:14550", &e));
  EXPECT_TRUE(io::parse_udp_target("[::1]:14550", &e));
  EXPECT_FALSE(io::parse_udp_target("localhost:14550", &e));
  EXPECT_NE(e.find("numeric"), std::string::npos);
  EXPECT_FALSE(io::parse_udp_target("127.0.0.1", &e));
  EXPECT_FALSE(io::parse_udp_target("127.0.0.1:0", &e));
  EXPECT_FALSE(io::parse_udp_target("127.0.0.1:65536", &e));
  EXPECT_FALSE(io::parse_udp_target("[::1]14550", &e));
}
