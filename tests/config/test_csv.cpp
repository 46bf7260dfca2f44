// SPDX-License-Identifier: MIT
// The replay CSV reader and the replay through the pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "attitude/flags.hpp"
#include "config_path.hpp"
#include "csv.hpp"
#include "replay.hpp"

using namespace att;

namespace {
std::FILE* from(const std::string& text) {
  return fmemopen(const_cast<char*>(text.data()), text.size(), "r");
}
const std::string kHeader = std::string(kRawCsvHeader) + "\n";
}  // namespace

TEST(Csv, ReadsRowsInTheReplayFormat) {
  const std::string text =
      kHeader + "0.005,0.1,-0.2,0.98,1.5,-2.5,3.25,25.5\n\n1e-2,0,0,1,0,0,0,26\n";
  std::FILE* f = from(text);
  RawCsvReader r(f, "in.csv");
  ImuSample s;
  ASSERT_TRUE(r.next(&s)) << r.error();
  EXPECT_DOUBLE_EQ(s.t_s, 0.005);
  EXPECT_TRUE(s.accel_g.isApprox(Vec3(0.1, -0.2, 0.98)));
  EXPECT_TRUE(s.gyro_dps.isApprox(Vec3(1.5, -2.5, 3.25)));
  EXPECT_DOUBLE_EQ(s.temp_c, 25.5);
  ASSERT_TRUE(r.next(&s));
  EXPECT_DOUBLE_EQ(s.t_s, 0.01);
  EXPECT_FALSE(r.next(&s));
  EXPECT_TRUE(r.error().empty()) << r.error();
  std::fclose(f);
}

TEST(Csv, BadInputNamesFileAndLine) {
  struct Case {
    std::string text, expect;
  } cases[] = {
      {"", "in.csv: empty input"},
      {"t,a,b\n", "in.csv:1: expected header"},
      {kHeader + "0,0,0,1,0,0,0,25\n0,0,0,1,0,0,25\n",
       "in.csv:3: expected 8 comma-separated fields, got 7"},
      {kHeader + "0,0,0,1,0,0,0,25,9\n", "in.csv:2: expected 8 fields, got more"},
      {kHeader + "0,0,x,1,0,0,0,25\n", "in.csv:2: field 3 ay_g (\"x\") is not a number"},
      {kHeader + "0,0,nan,1,0,0,0,25\n", "in.csv:2: field 3 ay_g is not finite"},
      {kHeader + "0,0,,1,0,0,0,25\n", "in.csv:2: field 3"},
      {kHeader + std::string(5000, '1') + "\n", "in.csv:2: line longer than 4096 bytes"},
      // strtod's hex is no time: the error is on its own line, not "out of order" on the next.
      {kHeader + "0.005,0,0,1,0,0,0,25\n0x10,0,0,1,0,0,0,25\n0.015,0,0,1,0,0,0,25\n",
       "in.csv:3: field 1 t_s (\"0x10\") is not a decimal number"},
      // Beyond twice the MPU-6050's +-16 g full scale; outside its storage range
      // -40 .. 125 degC (PS 7.1) with 10 below.
      {kHeader + "0,0,1e12,1,0,0,0,25\n", "in.csv:2: ay_g 1e+12 is beyond +-32 g"},
      {kHeader + "0,0,0,-32.5,0,0,0,25\n", "in.csv:2: az_g -32.5 is beyond +-32 g"},
      {kHeader + "0,0,0,1,0,0,0,-300\n", "in.csv:2: temp_c -300 is outside -50 .. 125 degC"},
      {kHeader + "0,0,0,1,0,0,0,-50.5\n", "in.csv:2: temp_c -50.5 is outside"},
      {kHeader + "0,0,0,1,0,0,0,125.5\n", "in.csv:2: temp_c 125.5 is outside"},
  };
  for (const auto& c : cases) {
    // fmemopen needs a non-empty buffer that outlives the stream: /dev/null for "".
    std::FILE* f = c.text.empty() ? std::fopen("/dev/null", "r") : from(c.text);
    RawCsvReader r(f, "in.csv");
    ImuSample s;
    while (r.next(&s)) {
    }
    EXPECT_NE(r.error().find(c.expect), std::string::npos) << "got: " << r.error();
    std::fclose(f);
  }
}

TEST(Csv, ReadingsAtTheRangeLimitsAreSamples) {
  // 32 g (twice the +-16 g full scale) and -50 / 125 degC are still readings (a
  // calibration sweep goes past the 85 degC operating range: the seed's to 100).
  const std::string text = kHeader + "0,32,-32,1,0,0,0,-50\n0.005,0,0,1,0,0,0,125\n";
  std::FILE* f = from(text);
  RawCsvReader r(f, "in.csv");
  ImuSample s;
  EXPECT_TRUE(r.next(&s)) << r.error();
  EXPECT_TRUE(r.next(&s)) << r.error();
  EXPECT_DOUBLE_EQ(s.temp_c, 125.0);
  std::fclose(f);
}

TEST(Replay, LevelChipGivesLevelAttitudeAndOneRowPerSample) {
  // Default mounting roll180: chip flat, Z up reads +1 g -> roll 0, pitch 0.
  std::string text = kHeader;
  for (int i = 0; i < 200; ++i) text += std::to_string(i * 0.005) + ",0,0,1,0,0,0,25\n";
  std::FILE* f = from(text);
  std::string out, err;
  ReplayStats st;
  ASSERT_TRUE(replay_csv(f, "in.csv", PipelineParams{}, &out, &st, &err)) << err;
  std::fclose(f);
  EXPECT_EQ(st.rows, 200u);
  EXPECT_EQ(st.accepted, 200u);
  EXPECT_EQ(out.rfind(std::string("t_s,roll_deg,pitch_deg,yaw_deg,flags"), 0), 0u);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 201);
  // Last row: roll, pitch, yaw all 0 within print precision.
  const auto last = out.substr(out.rfind('\n', out.size() - 2) + 1);
  double t, r, p, y;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf,%lf", &t, &r, &p, &y), 4);
  EXPECT_NEAR(r, 0.0, 1e-3);
  EXPECT_NEAR(p, 0.0, 1e-3);
  EXPECT_NEAR(y, 0.0, 1e-3);
}

TEST(Replay, ChipTiltedRightSideDownGivesPositiveRoll) {
  // Body rolled +30 deg (right side down): the chip's +y (body left) points up, so
  // chip accel = (0, sin 30, cos 30) g with the default roll180 mounting.
  std::string text = kHeader;
  for (int i = 0; i < 100; ++i) text += std::to_string(i * 0.005) + ",0,0.5,0.8660254,0,0,0,25\n";
  std::FILE* f = from(text);
  std::string out, err;
  ReplayStats st;
  ASSERT_TRUE(replay_csv(f, "in.csv", PipelineParams{}, &out, &st, &err)) << err;
  std::fclose(f);
  const auto last = out.substr(out.rfind('\n', out.size() - 2) + 1);
  double t, r, p;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf", &t, &r, &p), 3);
  EXPECT_NEAR(r, 30.0, 0.01);
  EXPECT_NEAR(p, 0.0, 0.01);
}

TEST(Replay, TheFieldColumnsReferenceTheYaw) {
  // A level body heading 50 deg (east of north) in a field of 20 µT north and 45 µT down
  // (dip 66 deg): body FRD reads Rz(50)^T (20, 0, 45) = (20 cos 50, -20 sin 50, 45); the
  // default mounting roll180 reads it on the chip as (x, -y, -z). One row in four has
  // a field (the magnetometer samples slower than the IMU).
  const double c = std::cos(50.0 * M_PI / 180.0), sn = std::sin(50.0 * M_PI / 180.0);
  char field[96];
  std::snprintf(field, sizeof field, ",%.6f,%.6f,%.6f", 20.0 * c, 20.0 * sn, -45.0);
  std::string text = std::string(kRawCsvMagHeader) + "\n";
  for (int i = 0; i < 400; ++i)
    text += std::to_string(i * 0.005) + ",0,0,1,0,0,0,25" + (i % 4 == 0 ? field : ",,,") + "\n";
  std::FILE* f = from(text);
  std::string out, err;
  ReplayStats st;
  ASSERT_TRUE(replay_csv(f, "in.csv", PipelineParams{}, &out, &st, &err)) << err;
  std::fclose(f);
  EXPECT_EQ(st.mag_rows, 100u);
  EXPECT_EQ(st.counters.mag_accepted, 100u);
  const auto last = out.substr(out.rfind('\n', out.size() - 2) + 1);
  double t, r, p, y;
  unsigned flags = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf,%lf,%u", &t, &r, &p, &y, &flags), 5);
  EXPECT_NEAR(y, 50.0, 0.01);
  EXPECT_NEAR(r, 0.0, 0.01);
  EXPECT_EQ(flags & kFlagYawUnreferenced, 0u);
}

TEST(Replay, ConfigPathsResolveFromTheConfigFolder) {
  EXPECT_EQ(resolve_config_path("/etc/attituded/attituded.toml", "tempcal.toml"),
            "/etc/attituded/tempcal.toml");
  EXPECT_EQ(resolve_config_path("/etc/attituded/attituded.toml", "/var/lib/t.toml"),
            "/var/lib/t.toml");
  EXPECT_EQ(resolve_config_path("attituded.toml", "t.toml"), "t.toml");
}
