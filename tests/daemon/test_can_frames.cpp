// SPDX-License-Identifier: MIT
// The CAN encoder against proto/attituded.dbc: every frame is decoded with the DBC's
// own start bit, length, byte order, sign, factor and offset (dbc.cpp, bit by bit),
// and must give back the snapshot within one LSB. Saturation values come from the
// DBC's [min|max]; IDs and DLC from its BO_ lines. The snapshot carries its attitude as
// a quaternion made from known Euler angles (tests/support/euler_quat.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "can_frames.hpp"
#include "dbc.hpp"
#include "euler_quat.hpp"
#include "flag_names.hpp"

namespace att::io {
namespace {

const dbc::Database& database() {
  static const dbc::Database db = [] {
    std::ifstream in(ATT_DBC_FILE);
    std::stringstream ss;
    ss << in.rdbuf();
    dbc::ParseError err;
    auto parsed = dbc::parse(ss.str(), &err);
    if (!parsed) ADD_FAILURE() << ATT_DBC_FILE << ":" << err.line << ": " << err.message;
    return parsed.value_or(dbc::Database{});
  }();
  return db;
}

const dbc::Message& msg(const char* name) {
  const dbc::Message* m = database().message(name);
  if (m == nullptr) {
    ADD_FAILURE() << "DBC has no message " << name;
    static const dbc::Message empty;
    return empty;
  }
  return *m;
}

double phys(const dbc::Message& m, const char* signal, const can_frame& f) {
  const dbc::Signal* s = m.signal(signal);
  if (s == nullptr) {
    ADD_FAILURE() << m.name << " has no signal " << signal;
    return std::numeric_limits<double>::quiet_NaN();
  }
  return dbc::decode(*s, f.data, f.can_dlc);
}

double lsb(const dbc::Message& m, const char* signal) {
  const dbc::Signal* s = m.signal(signal);
  return s != nullptr ? s->factor : 0.0;
}

// Euler angles of sample_snapshot(), deg.
constexpr EulerDeg kSampleAngles{-12.345, 45.678, 179.99};

AttitudeSnapshot sample_snapshot() {
  AttitudeSnapshot s;
  s.seq = 42;
  s.t_s = 12.5;
  s.q_nb = test::quat_from_euler_deg(kSampleAngles.roll_deg, kSampleAngles.pitch_deg,
                                     kSampleAngles.yaw_deg);
  s.rate_dps = {1.23, -250.5, 1999.0};
  s.accel_g = {0.012, -0.5, -1.003};
  s.temp_c = 36.53;
  s.dt_s = 0.005;
  s.flags = kFlagYawUnreferenced | kFlagNoTempcal | kFlagSaturated;
  return s;
}

// Physical value within one LSB of the DBC signal (rounding gives half an LSB).
#define EXPECT_WITHIN_LSB(m, sig, frame, expected) \
  EXPECT_NEAR(phys(m, sig, frame), (expected), lsb(m, sig)) << sig

// Signals <prefix>X, <prefix>Y, <prefix>Z against a vector.
void expect_xyz_within_lsb(const dbc::Message& m, const std::string& prefix, const can_frame& f,
                           const std::array<double, 3>& v) {
  const char* axes[] = {"X", "Y", "Z"};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string name = prefix + axes[i];
    EXPECT_WITHIN_LSB(m, name.c_str(), f, v[i]);
  }
}

TEST(Dbc, ParsesTheFourMessages) {
  const auto& db = database();
  ASSERT_EQ(db.messages.size(), 4u);
  EXPECT_EQ(msg("ATTITUDE").signals.size(), 5u);
  EXPECT_EQ(msg("RATES").signals.size(), 5u);  // with StatusHigh
  EXPECT_EQ(msg("ACCEL_TEMP").signals.size(), 5u);
  EXPECT_EQ(msg("QUATERNION").signals.size(), 5u);
  const dbc::Signal* roll = msg("ATTITUDE").signal("Roll");
  ASSERT_NE(roll, nullptr);
  EXPECT_EQ(roll->start_bit, 0);
  EXPECT_EQ(roll->length, 16);
  EXPECT_TRUE(roll->little_endian);
  EXPECT_TRUE(roll->is_signed);
  EXPECT_DOUBLE_EQ(roll->factor, 0.01);
  EXPECT_EQ(roll->unit, "deg");
}

TEST(Dbc, ParserRejectsMalformedSignal) {
  dbc::ParseError err;
  EXPECT_FALSE(dbc::parse("BO_ 1 X: 8 N\n SG_ A : 0|16@3- (1,0) [0|1] \"\" N\n", &err));
  EXPECT_EQ(err.line, 2);
}

TEST(Dbc, DecodesMotorolaAndIntelFields) {
  // Hand-made bytes: Intel 12-bit at bit 4 = 0xABC; Motorola 16-bit with MSB at bit 7.
  const std::uint8_t data[8] = {0xC0, 0xAB, 0x12, 0x34, 0, 0, 0, 0};
  auto field = [](int start, int length, bool little_endian, bool is_signed) {
    dbc::Signal s;
    s.start_bit = start;
    s.length = length;
    s.little_endian = little_endian;
    s.is_signed = is_signed;
    return s;
  };
  const dbc::Signal intel = field(4, 12, true, false);
  EXPECT_EQ(dbc::extract_raw(intel, data, 8), 0xABC);
  const dbc::Signal moto = field(23, 16, false, false);
  EXPECT_EQ(dbc::extract_raw(moto, data, 8), 0x1234);
  const dbc::Signal neg = field(8, 8, true, true);
  EXPECT_EQ(dbc::extract_raw(neg, data, 8), static_cast<std::int8_t>(0xAB));
}

TEST(CanFrames, IdsAndDlcMatchTheDbc) {
  const AttitudeSnapshot s = sample_snapshot();
  EXPECT_EQ(encode_attitude(s, 0).can_id, msg("ATTITUDE").id);
  EXPECT_EQ(encode_rates(s, 0).can_id, msg("RATES").id);
  EXPECT_EQ(encode_accel_temp(s, 0).can_id, msg("ACCEL_TEMP").id);
  EXPECT_EQ(encode_quaternion(s, 0).can_id, msg("QUATERNION").id);
  for (const can_frame& f : {encode_attitude(s, 0), encode_rates(s, 0), encode_accel_temp(s, 0),
                             encode_quaternion(s, 0)}) {
    EXPECT_EQ(f.can_dlc, 8);
    EXPECT_EQ(f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG), 0u);
  }
}

TEST(CanFrames, BaseIdShiftsAllFour) {
  const AttitudeSnapshot s = sample_snapshot();
  EXPECT_EQ(encode_attitude(s, 0, 0x320).can_id, 0x320u);
  EXPECT_EQ(encode_rates(s, 0, 0x320).can_id, 0x321u);
  EXPECT_EQ(encode_accel_temp(s, 0, 0x320).can_id, 0x322u);
  EXPECT_EQ(encode_quaternion(s, 0, 0x320).can_id, 0x323u);
  EXPECT_TRUE(can_base_id_valid(0x7FC));  // QUATERNION at 0x7FF
  EXPECT_FALSE(can_base_id_valid(0x7FD));
}

// The quaternion decodes through the DBC to the one made from the Euler angles (the
// half-angle closed form, tests/support/euler_quat.hpp), with w >= 0: -q, the same
// rotation, goes out as q. 15 bits at 2^-14: within one LSB per component.
TEST(CanFrames, QuaternionDecodesThroughTheDbcWithWNonNegative) {
  const auto& m = msg("QUATERNION");
  EXPECT_DOUBLE_EQ(lsb(m, "Qw"), 1.0 / 16384.0);
  const char* names[] = {"Qw", "Qx", "Qy", "Qz"};
  for (double roll = -179.0; roll <= 180.0; roll += 41.3)
    for (double pitch = -85.0; pitch <= 85.0; pitch += 24.1)
      for (double yaw = -179.5; yaw <= 180.0; yaw += 37.9) {
        AttitudeSnapshot s;
        s.q_nb = test::quat_from_euler_deg(roll, pitch, yaw);
        const double sign = s.q_nb[0] < 0.0 ? -1.0 : 1.0;
        for (int flip = 0; flip < 2; ++flip) {
          const can_frame f = encode_quaternion(s, 3);
          double norm2 = 0.0;
          for (std::size_t i = 0; i < 4; ++i) {
            const double want = sign * (flip ? -1.0 : 1.0) * s.q_nb[i];
            EXPECT_WITHIN_LSB(m, names[i], f, want) << roll << " " << pitch << " " << yaw;
            norm2 += phys(m, names[i], f) * phys(m, names[i], f);
          }
          EXPECT_GE(phys(m, "Qw", f), 0.0);
          EXPECT_NEAR(std::sqrt(norm2), 1.0, 4.0 / 16384.0);
          EXPECT_EQ(phys(m, "Counter", f), 3.0);
          for (double& c : s.q_nb) c = -c;
        }
      }
}

// The identity's w = 1 is one LSB beyond the 15-bit range: it saturates at the DBC's
// max, never wraps to -1.
TEST(CanFrames, QuaternionIdentitySaturatesAtTheDbcMax) {
  const auto& m = msg("QUATERNION");
  AttitudeSnapshot s;
  s.q_nb = {1.0, 0.0, 0.0, 0.0};
  const can_frame f = encode_quaternion(s, 0);
  EXPECT_DOUBLE_EQ(phys(m, "Qw", f), m.signal("Qw")->max);
  EXPECT_DOUBLE_EQ(phys(m, "Qx", f), 0.0);
  s.q_nb = {-1.0, 0.0, 0.0, 0.0};  // the same rotation
  EXPECT_DOUBLE_EQ(phys(m, "Qw", encode_quaternion(s, 0)), m.signal("Qw")->max);
}

TEST(CanFrames, AttitudeDecodesThroughTheDbc) {
  const AttitudeSnapshot s = sample_snapshot();
  const can_frame f = encode_attitude(s, 7);
  const auto& m = msg("ATTITUDE");
  EXPECT_WITHIN_LSB(m, "Roll", f, kSampleAngles.roll_deg);
  EXPECT_WITHIN_LSB(m, "Pitch", f, kSampleAngles.pitch_deg);
  EXPECT_WITHIN_LSB(m, "Yaw", f, kSampleAngles.yaw_deg);
  EXPECT_EQ(phys(m, "Status", f), static_cast<double>(s.flags));
  EXPECT_EQ(phys(m, "Counter", f), 7.0);
}

TEST(CanFrames, StatusBitsNamedInTheDbcAreTheFlagBits) {
  // Flag bits 0..11 are ATTITUDE.Status, bits 12.. RATES.StatusHigh (shifted down 12):
  // together the DBC's two value tables name every flag, in order.
  const dbc::Signal* status = msg("ATTITUDE").signal("Status");
  const dbc::Signal* high = msg("RATES").signal("StatusHigh");
  ASSERT_NE(status, nullptr);
  ASSERT_NE(high, nullptr);
  ASSERT_EQ(status->values.size(), 12u);
  ASSERT_EQ(status->values.size() + high->values.size(), std::size(kFlagNames));
  for (std::size_t i = 0; i < std::size(kFlagNames); ++i) {
    const bool low = i < 12;
    const auto& v = low ? status->values[i] : high->values[i - 12];
    EXPECT_EQ(v.first, std::int64_t{1} << (low ? i : i - 12));
    EXPECT_EQ(v.second, kFlagNames[i].name);
    EXPECT_EQ(kFlagNames[i].bit, 1u << i);
  }
  for (const auto& fl : kFlagNames) {  // each bit alone survives the encoder, in one place
    AttitudeSnapshot s;
    s.flags = fl.bit;
    const double low = phys(msg("ATTITUDE"), "Status", encode_attitude(s, 0));
    const double up = phys(msg("RATES"), "StatusHigh", encode_rates(s, 0));
    EXPECT_EQ(low + up * 4096.0, fl.bit) << fl.name;
    EXPECT_TRUE(low == 0.0 || up == 0.0) << fl.name;
  }
}

TEST(CanFrames, RatesDecodeThroughTheDbc) {
  const AttitudeSnapshot s = sample_snapshot();
  const can_frame f = encode_rates(s, 3);
  const auto& m = msg("RATES");
  expect_xyz_within_lsb(m, "Rate", f, s.rate_dps);
  EXPECT_EQ(phys(m, "Counter", f), 3.0);
  // Full gyro range of the MPU-6050 fits without saturation.
  AttitudeSnapshot full;
  full.rate_dps = {2000.0, -2000.0, 0.0625};
  const can_frame g = encode_rates(full, 0);
  expect_xyz_within_lsb(m, "Rate", g, {2000.0, -2000.0, 0.0625});
}

TEST(CanFrames, AccelTempDecodeThroughTheDbc) {
  const AttitudeSnapshot s = sample_snapshot();
  const can_frame f = encode_accel_temp(s, 15);
  const auto& m = msg("ACCEL_TEMP");
  expect_xyz_within_lsb(m, "Acc", f, s.accel_g);
  EXPECT_WITHIN_LSB(m, "Temperature", f, s.temp_c);
  EXPECT_EQ(phys(m, "Counter", f), 15.0);
  AttitudeSnapshot cold;
  cold.temp_c = -40.0;  // MPU-6050 operating range
  EXPECT_WITHIN_LSB(m, "Temperature", encode_accel_temp(cold, 0), -40.0);
}

TEST(CanFrames, SweepOfValuesAgreesWithTheDbc) {
  const auto& ma = msg("ATTITUDE");
  const auto& mr = msg("RATES");
  const auto& mt = msg("ACCEL_TEMP");
  for (int i = -180; i <= 180; i += 7) {
    const EulerDeg e{i + 0.003 * i, i / 2.0 - 0.004, -i + 0.0049};
    AttitudeSnapshot s;
    s.rate_dps = {i * 11.1, -i * 5.5, i * 0.013};
    s.accel_g = {i / 12.0, -i / 20.0, i * 0.0011};
    s.temp_c = i / 2.5;
    const can_frame a = encode_attitude(e, 0, 0), r = encode_rates(s, 0),
                    t = encode_accel_temp(s, 0);
    EXPECT_WITHIN_LSB(ma, "Roll", a, e.roll_deg);
    EXPECT_WITHIN_LSB(ma, "Pitch", a, e.pitch_deg);
    EXPECT_WITHIN_LSB(ma, "Yaw", a, e.yaw_deg);
    expect_xyz_within_lsb(mr, "Rate", r, s.rate_dps);
    expect_xyz_within_lsb(mt, "Acc", t, s.accel_g);
    EXPECT_WITHIN_LSB(mt, "Temperature", t, s.temp_c);
  }
}

// Out of range: the decoded value is the DBC's min or max, never a wrapped value.
TEST(CanFrames, SaturatesAtTheDbcRangeEnds) {
  const auto& ma = msg("ATTITUDE");
  const auto& mr = msg("RATES");
  const auto& mt = msg("ACCEL_TEMP");
  auto sig = [](const dbc::Message& m, const char* n) { return *m.signal(n); };
  const EulerDeg angles_hi{1000.0, std::numeric_limits<double>::infinity(),
                           327.68};  // yaw one LSB above the max
  AttitudeSnapshot hi;
  hi.rate_dps = {5000.0, 2048.0, 1e9};
  hi.accel_g = {40.0, 32.768, 1e6};
  hi.temp_c = 150.0;
  const EulerDeg angles_lo{-1000.0, -std::numeric_limits<double>::infinity(), -327.69};
  AttitudeSnapshot lo;
  lo.rate_dps = {-5000.0, -2048.1, -1e9};
  lo.accel_g = {-40.0, -32.769, -1e6};
  lo.temp_c = -150.0;
  const can_frame ah = encode_attitude(angles_hi, 0, 0), al = encode_attitude(angles_lo, 0, 0);
  for (const char* n : {"Roll", "Pitch", "Yaw"}) {
    EXPECT_NEAR(phys(ma, n, ah), sig(ma, n).max, 1e-9) << n;
    EXPECT_NEAR(phys(ma, n, al), sig(ma, n).min, 1e-9) << n;
  }
  const can_frame rh = encode_rates(hi, 0), rl = encode_rates(lo, 0);
  for (const char* n : {"RateX", "RateY", "RateZ"}) {
    EXPECT_NEAR(phys(mr, n, rh), sig(mr, n).max, 1e-9) << n;
    EXPECT_NEAR(phys(mr, n, rl), sig(mr, n).min, 1e-9) << n;
  }
  const can_frame th = encode_accel_temp(hi, 0), tl = encode_accel_temp(lo, 0);
  for (const char* n : {"AccX", "AccY", "AccZ", "Temperature"}) {
    EXPECT_NEAR(phys(mt, n, th), sig(mt, n).max, 1e-9) << n;
    EXPECT_NEAR(phys(mt, n, tl), sig(mt, n).min, 1e-9) << n;
  }
}

TEST(CanFrames, NanEncodesZero) {
  const EulerDeg e{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  AttitudeSnapshot s;
  s.temp_c = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(phys(msg("ATTITUDE"), "Roll", encode_attitude(e, 0, 0)), 0.0);
  EXPECT_EQ(phys(msg("ACCEL_TEMP"), "Temperature", encode_accel_temp(s, 0)), 0.0);
  // A quaternion of NaNs: every angle encodes 0.
  s.q_nb.fill(std::numeric_limits<double>::quiet_NaN());
  for (const char* n : {"Roll", "Pitch", "Yaw"})
    EXPECT_EQ(phys(msg("ATTITUDE"), n, encode_attitude(s, 0)), 0.0) << n;
}

// The snapshot's quaternion goes out as ZYX Euler angles: a sweep over roll, pitch and
// yaw (inside their ranges, away from the pitch singularity) decodes to the angles the
// quaternion was made of, for q and for -q (the same rotation).
TEST(CanFrames, QuaternionGoesOutAsItsEulerAngles) {
  const auto& m = msg("ATTITUDE");
  for (double roll = -179.0; roll <= 180.0; roll += 23.9)
    for (double pitch = -85.0; pitch <= 85.0; pitch += 17.3)
      for (double yaw = -179.5; yaw <= 180.0; yaw += 31.7) {
        AttitudeSnapshot s;
        s.q_nb = test::quat_from_euler_deg(roll, pitch, yaw);
        EXPECT_WITHIN_LSB(m, "Roll", encode_attitude(s, 0), roll);
        EXPECT_WITHIN_LSB(m, "Pitch", encode_attitude(s, 0), pitch);
        EXPECT_WITHIN_LSB(m, "Yaw", encode_attitude(s, 0), yaw);
        for (double& c : s.q_nb) c = -c;
        EXPECT_WITHIN_LSB(m, "Roll", encode_attitude(s, 0), roll);
        EXPECT_WITHIN_LSB(m, "Yaw", encode_attitude(s, 0), yaw);
      }
}

TEST(CanFrames, CounterRollsOverWithinItsField) {
  const AttitudeSnapshot s = sample_snapshot();
  const dbc::Signal* c = msg("RATES").signal("Counter");
  ASSERT_NE(c, nullptr);
  const double counter_max = c->max;  // 15 per the DBC
  for (int i = 0; i < 40; ++i) {
    const auto counter = static_cast<std::uint8_t>(i);
    const double expected = std::fmod(i, counter_max + 1.0);
    EXPECT_EQ(phys(msg("ATTITUDE"), "Counter", encode_attitude(s, counter)), expected);
    EXPECT_EQ(phys(msg("RATES"), "Counter", encode_rates(s, counter)), expected);
    EXPECT_EQ(phys(msg("ACCEL_TEMP"), "Counter", encode_accel_temp(s, counter)), expected);
    // The counter never spills into the neighbouring signals.
    EXPECT_WITHIN_LSB(msg("ATTITUDE"), "Yaw", encode_attitude(s, counter), kSampleAngles.yaw_deg);
    EXPECT_EQ(phys(msg("ATTITUDE"), "Status", encode_attitude(s, counter)), s.flags);
  }
}

TEST(CanFrames, StatusHighOfRatesHoldsOnlyTheFlagsAboveBit11) {
  AttitudeSnapshot s = sample_snapshot();
  s.rate_dps = {-1.0, -1.0, -1.0};  // all ones in the rate fields
  s.flags = 0xFFFu;                 // every ATTITUDE.Status bit: none of them here
  can_frame f = encode_rates(s, 0);
  EXPECT_EQ(f.data[6], 0);
  EXPECT_EQ(f.data[7] & 0x0F, 0);
  s.flags = 0xFFFu | kFlagSamplesLost;
  f = encode_rates(s, 0);
  EXPECT_EQ(f.data[6], 0x01);  // flag bit 12 is StatusHigh's bit 0, bit 48 of the frame
  EXPECT_EQ(f.data[7] & 0x0F, 0);
}

}  // namespace
}  // namespace att::io
