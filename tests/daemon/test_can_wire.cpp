// SPDX-License-Identifier: MIT
// CAN frames against bytes worked out by hand from proto/attituded.dbc, not from the
// encoder or the DBC decoder. Each signal is Intel (@1): its raw value occupies bits
// start..start+len-1 counting from bit 0 of byte 0, low byte first. raw = round(phys /
// factor) (offsets are 0); signed (-) values are two's complement in len bits.
//
// The values are chosen so that rounding to nearest and truncation (toward zero or
// toward -inf) give different bytes: each fractional part of phys / factor is named.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "can_frames.hpp"
#include "euler_quat.hpp"

namespace att::io {
namespace {

using Bytes = std::array<std::uint8_t, 8>;

Bytes bytes_of(const can_frame& f) {
  Bytes b{};
  std::memcpy(b.data(), f.data, 8);
  return b;
}

TEST(CanWire, AttitudeFrameIsTheHandDerivedBytes) {
  EulerDeg e;
  e.roll_deg = 12.348;  // BO_ 256 Roll 0|16@1- (0.01): 1234.8 -> 1235 = 0x04D3 (trunc 1234)
  e.pitch_deg =
      -45.678;         // Pitch 16|16@1-: -4567.8 -> -4568 = 0x10000 - 4568 = 0xEE28 (trunc -4567)
  e.yaw_deg = -1.002;  // Yaw 32|16@1-: -100.2 -> -100 = 0xFF9C (floor -101)
  // Status 48|12@1+: VAL_ yaw_unreferenced 2 | no_tempcal 8 | saturated 1024 = 0x40A;
  // Counter 60|4@1+ = 11 = 0xB. Bits 48..63 = 0xB40A: byte 6 0x0A, byte 7 0xB4.
  const can_frame f = encode_attitude(e, 2u | 8u | 1024u, 11);
  EXPECT_EQ(f.can_id, 256u);  // BO_ 256
  EXPECT_EQ(f.can_dlc, 8);    // ATTITUDE: 8
  EXPECT_EQ(bytes_of(f), (Bytes{0xD3, 0x04, 0x28, 0xEE, 0x9C, 0xFF, 0x0A, 0xB4}));
}

TEST(CanWire, RatesFrameIsTheHandDerivedBytes) {
  AttitudeSnapshot s;
  // BO_ 257, factor 0.0625 deg/s (a power of two: phys / factor is exact).
  s.rate_dps = {1.2375,    // RateX 0|16@1-: 19.8 -> 20 = 0x0014 (trunc 19)
                -250.55,   // RateY 16|16@1-: -4008.8 -> -4009 = 0xF057 (trunc -4008)
                1999.05};  // RateZ 32|16@1-: 31984.8 -> 31985 = 0x7CF1
  // StatusHigh 48|12@1+ = flags >> 12: samples_lost (VAL_ 257 1) = 1 when the flags
  // hold 4096, none of ATTITUDE's bits (yaw_unreferenced 2 stays out);
  // Counter 60|4@1+ = 5. Bits 48..63 = 0x5001: byte 6 0x01, byte 7 0x50.
  s.flags = 4096u | 2u;
  const can_frame f = encode_rates(s, 5);
  EXPECT_EQ(f.can_id, 257u);
  EXPECT_EQ(f.can_dlc, 8);
  EXPECT_EQ(bytes_of(f), (Bytes{0x14, 0x00, 0x57, 0xF0, 0xF1, 0x7C, 0x01, 0x50}));
}

TEST(CanWire, AccelTempFrameIsTheHandDerivedBytes) {
  AttitudeSnapshot s;
  // BO_ 258, factor 0.001 g.
  s.accel_g = {0.0127,    // AccX 0|16@1-: 12.7 -> 13 = 0x000D (trunc 12)
               -0.5004,   // AccY 16|16@1-: -500.4 -> -500 = 0xFE0C (floor -501)
               -1.0038};  // AccZ 32|16@1-: -1003.8 -> -1004 = 0xFC14 (trunc -1003)
  s.temp_c = 36.53;       // Temperature 48|12@1- (0.05): 730.6 -> 731 = 0x2DB (trunc 730)
  // Counter 60|4@1+ = 15. Bits 48..63 = 0xF2DB: byte 6 0xDB, byte 7 0xF2.
  const can_frame f = encode_accel_temp(s, 15);
  EXPECT_EQ(f.can_id, 258u);
  EXPECT_EQ(f.can_dlc, 8);
  EXPECT_EQ(bytes_of(f), (Bytes{0x0D, 0x00, 0x0C, 0xFE, 0x14, 0xFC, 0xDB, 0xF2}));

  // A negative temperature in the 12-bit field: -10.04 degC / 0.05 = -200.8 -> -201,
  // 0x1000 - 201 = 0xF37; with counter 0, bits 48..63 = 0x0F37.
  s.temp_c = -10.04;
  const Bytes cold = bytes_of(encode_accel_temp(s, 0));
  EXPECT_EQ(cold[6], 0x37);
  EXPECT_EQ(cold[7], 0x0F);
}

// The 16-bit Intel signal at start bit `start` (a multiple of 8), as two's complement.
std::int16_t int16_at(const can_frame& f, int start) {
  const auto lo = static_cast<std::uint16_t>(f.data[start / 8]);
  const auto hi = static_cast<std::uint16_t>(f.data[start / 8 + 1]);
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(lo | (hi << 8)));
}

TEST(CanWire, EveryValueIsWithinHalfAnLsbOfItsCode) {
  // Round to nearest: |raw * lsb - phys| <= lsb / 2 for any phys inside the range.
  // Truncation misses by up to a whole LSB, so it fails here for most fractions.
  // Factors from the DBC: Roll 0.01 deg, RateX 0.0625 deg/s, AccX 0.001 g.
  struct Signal {
    double lsb, span;
    can_frame (*encode)(const AttitudeSnapshot&, std::uint8_t, std::uint32_t);
    void (*set)(AttitudeSnapshot&, double);
  };
  const Signal signals[] = {
      // Roll through the snapshot's quaternion (its conversion error, ~1e-13 deg, is far
      // inside the 1e-9 LSB slack); within (-180, 180], where roll does not wrap.
      {0.01, 179.0, encode_attitude,
       [](AttitudeSnapshot& s, double v) { s.q_nb = test::quat_from_euler_deg(v, 0.0, 0.0); }},
      {0.0625, 2000.0, encode_rates, [](AttitudeSnapshot& s, double v) { s.rate_dps[0] = v; }},
      {0.001, 30.0, encode_accel_temp, [](AttitudeSnapshot& s, double v) { s.accel_g[0] = v; }},
  };
  for (const Signal& sig : signals) {
    double worst = 0.0;
    for (int i = -5000; i <= 5000; ++i) {
      // 10001 values spread over (-span, span) at a step incommensurate with the LSB.
      const double v = sig.span * (i / 5000.0) * 0.999 + 0.123456789 * sig.lsb;
      AttitudeSnapshot s;
      sig.set(s, v);
      const can_frame f = sig.encode(s, 0, kDefaultCanBaseId);
      worst = std::max(worst, std::abs(int16_at(f, 0) * sig.lsb - v));
    }
    // 1e-9 of an LSB for the floating-point error of phys / lsb.
    EXPECT_LE(worst, 0.5 * sig.lsb * (1.0 + 1e-9)) << "lsb " << sig.lsb;
    EXPECT_GT(worst, 0.45 * sig.lsb) << "the sweep reaches the rounding boundary";
  }
}

}  // namespace
}  // namespace att::io
