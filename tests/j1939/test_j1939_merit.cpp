// SPDX-License-Identifier: MIT
// J1939Sender's figures of merit for each sensor state, read from the status byte of
// every PGN it sends. SAE J1939-71 figure of merit (SPN 4979/4981 for SSI2, 4980 and on
// for the rates and accelerations): 00 fully functional, 01 degraded, 10 error, 11 not
// available; compensation (SPN 4978/4980): 01 on, 10 error. Stuck data (the chip gives
// the same bytes every read) measures nothing: the same "error" as a sensor fault
// (proto/j1939.md).
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "flag_names.hpp"
#include "j1939_sender.hpp"
#include "snapshot_sample.hpp"

namespace io = att::io;
namespace j = att::io::j1939;

namespace {

// A bus that takes every frame and never contends: the claim stands after 250 ms.
struct QuietBus final : io::J1939SocketOps {
  std::map<std::uint32_t, std::vector<std::uint8_t>> last;  // by PGN
  int open(const std::string&, std::uint64_t, std::uint8_t) override { return 7; }
  int send(int, std::uint32_t pgn, std::uint8_t, const std::uint8_t* d, std::size_t n) override {
    last[pgn].assign(d, d + n);
    return 0;
  }
  int receive(int, io::J1939Received*) override { return 0; }
  void close(int) override {}
};

// Byte 7 (index 6) of SSI2, angular rate and acceleration for one sample with flags.
struct StatusBytes {
  int ssi2 = -1, rate = -1, accel = -1;
};
StatusBytes status_after(std::uint32_t flags) {
  QuietBus bus;
  io::J1939Sender s(io::J1939SenderParams{}, {}, &bus, [] { return 0.3; });
  s.on_poll(0.0);
  s.on_poll(0.3);  // the claim stands
  s.on_sample(att::test::sample(1, 0.3, flags));
  StatusBytes b;
  if (bus.last.count(j::kPgnSsi2)) b.ssi2 = bus.last[j::kPgnSsi2].at(6);
  if (bus.last.count(j::kPgnAngularRate)) b.rate = bus.last[j::kPgnAngularRate].at(6);
  if (bus.last.count(j::kPgnAcceleration)) b.accel = bus.last[j::kPgnAcceleration].at(6);
  return b;
}

// SSI2 byte 7: pitch compensation (bits 1-2), pitch merit (3-4), roll compensation (5-6),
// roll merit (7-8). Rate and acceleration byte 7: three merits in bits 1-6, bits 7-8
// not available (11).
constexpr int ssi2_byte(int compensation, int merit) {
  return compensation | merit << 2 | compensation << 4 | merit << 6;
}
constexpr int three_merits(int merit) { return merit | merit << 2 | merit << 4 | 0x3 << 6; }

constexpr int kFunctional = 0, kError = 2, kCompensationOn = 1, kCompensationError = 2;

}  // namespace

TEST(J1939Merit, AHealthySampleIsFunctionalWithCompensationOn) {
  const StatusBytes b = status_after(0);
  EXPECT_EQ(b.ssi2, ssi2_byte(kCompensationOn, kFunctional));  // 0x11
  EXPECT_EQ(b.rate, three_merits(kFunctional));                // 0xC0
  EXPECT_EQ(b.accel, three_merits(kFunctional));
}

TEST(J1939Merit, StuckDataIsAnErrorOnEveryPgn) {
  const StatusBytes b = status_after(att::kFlagStuckData);
  EXPECT_EQ(b.ssi2, ssi2_byte(kCompensationError, kError));  // 0xAA
  EXPECT_EQ(b.rate, three_merits(kError));                   // 0xEA
  EXPECT_EQ(b.accel, three_merits(kError));
}

TEST(J1939Merit, ASensorFaultIsAnErrorOnEveryPgn) {
  const StatusBytes b = status_after(att::kFlagSensorFault);
  EXPECT_EQ(b.ssi2, ssi2_byte(kCompensationError, kError));
  EXPECT_EQ(b.rate, three_merits(kError));
  EXPECT_EQ(b.accel, three_merits(kError));
}
