// SPDX-License-Identifier: MIT
// Test driver: runs att::io::Nmea2000Sender on a capturing bus (the test sink) through a
// fixed script and prints every frame it sends as a candump line, "(t) can0 ID#DATA",
// with "# phase" lines between the script's parts. The 29-bit ID is what the kernel's
// J1939 stack puts on the wire: priority << 26 | PGN << 8 | source address, a PDU1
// PGN (PF < 240) broadcast to 255. The decoding and the checks are done by an
// independent implementation (canboatjs, tests/nmea2000/decode.js).
//
// Script, samples at 200 Hz at roll 25 deg, pitch -12 deg:
//   claim      polls for 0.3 s: the claim stands at 0.25 s
//   unref      1 s, yaw unreferenced (gyro only), at rest
//   ref        1 s, yaw 30 deg referenced, turning at 5 deg/s (body rates from the
//              inverse Euler kinematics q = psi' sin(roll) cos(pitch), r = psi' cos(roll)
//              cos(pitch))
//   stale      0.5 s, sensor outage (stale, sensor_fault)
//   request    ISO Requests for 126996 and 60928 from address 0x20
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>

#include "euler_quat.hpp"
#include "flag_names.hpp"
#include "nmea2000_sender.hpp"

namespace io = att::io;

namespace {

double g_now_s = 0.0;

struct CandumpBus final : io::J1939SocketOps {
  std::uint8_t bound = 255;
  std::deque<io::J1939Received> rx;
  int open(const std::string&, std::uint64_t, std::uint8_t address) override {
    bound = address;
    return 3;
  }
  int send(int, std::uint32_t pgn, std::uint8_t prio, const std::uint8_t* d,
           std::size_t n) override {
    const bool pdu1 = ((pgn >> 8) & 0xFFu) < 240;
    const std::uint32_t id = std::uint32_t{prio} << 26 | (pdu1 ? (pgn | 0xFFu) : pgn) << 8 | bound;
    std::printf("(%.6f) can0 %08X#", g_now_s, id);
    for (std::size_t i = 0; i < n; ++i) std::printf("%02X", d[i]);
    std::printf("\n");
    return 0;
  }
  int receive(int, io::J1939Received* out) override {
    if (rx.empty()) return 0;
    *out = rx.front();
    rx.pop_front();
    return 1;
  }
  void close(int) override {}
  void request(std::uint32_t pgn) {
    io::J1939Received f;
    f.pgn = 0x0EA00 | 0xFF;  // to all
    f.sa = 0x20;
    f.len = 3;
    f.data[0] = static_cast<std::uint8_t>(pgn);
    f.data[1] = static_cast<std::uint8_t>(pgn >> 8);
    f.data[2] = static_cast<std::uint8_t>(pgn >> 16);
    rx.push_back(f);
  }
};

void run(io::Nmea2000Sender* s, std::uint64_t* seq, double seconds, double yaw_deg,
         double yaw_rate_dps, std::uint32_t flags) {
  constexpr double kRoll = 25.0, kPitch = -12.0, kDeg = std::numbers::pi / 180.0;
  const int n = static_cast<int>(std::lround(seconds * 200.0));
  for (int i = 0; i < n; ++i) {
    g_now_s += 0.005;
    s->on_poll(g_now_s);
    io::AttitudeSnapshot snap;
    snap.seq = ++*seq;
    snap.t_s = g_now_s;
    snap.dt_s = 0.005;
    snap.flags = flags;
    snap.q_nb = att::test::quat_from_euler_deg(kRoll, kPitch, yaw_deg);
    snap.rate_dps = {0.0, yaw_rate_dps * std::sin(kRoll * kDeg) * std::cos(kPitch * kDeg),
                     yaw_rate_dps * std::cos(kRoll * kDeg) * std::cos(kPitch * kDeg)};
    s->on_sample(snap);
  }
}

}  // namespace

int main() {
  CandumpBus bus;
  io::Nmea2000SenderParams p;
  p.name.identity_number = 12345;
  io::Nmea2000Sender s(p, {}, &bus);
  std::uint64_t seq = 0;
  std::printf("# claim\n");
  for (int i = 0; i <= 60; ++i) {
    s.on_poll(g_now_s);
    g_now_s += 0.005;
  }
  std::printf("# unref\n");
  run(&s, &seq, 1.0, 0.0, 0.0, att::kFlagYawUnreferenced);
  std::printf("# ref\n");
  run(&s, &seq, 1.0, 30.0, 5.0, 0);
  std::printf("# stale\n");
  run(&s, &seq, 0.5, 30.0, 5.0, att::kFlagStale | att::kFlagSensorFault);
  std::printf("# request\n");
  bus.request(126996);
  bus.request(60928);
  s.on_poll(g_now_s += 0.005);
  return 0;
}
