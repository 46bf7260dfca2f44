// SPDX-License-Identifier: MIT
// The [accel] section of the calibration file: the documented form, files with only
// [accel] or only [gyro.*], the round trip through format_tempcal, and every refusal
// naming file, line, key and value.
#include <gtest/gtest.h>

#include <string>

#include "tempcal_file.hpp"

using namespace att;

namespace {

const char* kAccelOnly =
    "[accel]\n"
    "offset = [0.031, -0.042, 0.012]\n"
    "scale = [1.003, 0.998, 1.012]\n";

std::string refusal(const std::string& text) {
  std::string err;
  EXPECT_FALSE(parse_tempcal(text, "cal.toml", &err)) << text;
  return err;
}

}  // namespace

TEST(AccelCalFile, AccelOnlyFileIsValid) {
  std::string err;
  const auto cal = parse_tempcal(kAccelOnly, "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  EXPECT_FALSE(cal->any());  // no gyro drift table
  EXPECT_FALSE(cal->empty());
  ASSERT_TRUE(cal->accel);
  EXPECT_EQ(cal->accel->offset_g, Vec3(0.031, -0.042, 0.012));
  EXPECT_EQ(cal->accel->scale, Vec3(1.003, 0.998, 1.012));
  EXPECT_FALSE(cal->accel->matrix);
}

TEST(AccelCalFile, GyroOnlyAndBothAreValid) {
  std::string err;
  const std::string gyro = "[gyro.x]\npoly = [0.1]\nt_min = 10.0\nt_max = 40.0\n";
  auto cal = parse_tempcal(gyro, "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  EXPECT_FALSE(cal->accel);
  cal = parse_tempcal(gyro + kAccelOnly, "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  EXPECT_TRUE(cal->any());
  EXPECT_TRUE(cal->accel);
  // Nothing at all stays an error.
  EXPECT_NE(refusal("# empty\n").find("nothing to compensate"), std::string::npos);
}

TEST(AccelCalFile, MatrixFormAndRoundTrip) {
  std::string err;
  auto cal = parse_tempcal(
      "[accel]\noffset = [0.01, 0, -0.02]\nmatrix = [[1.01, 0.002, -0.004], [0.003, 0.99, "
      "0.001], [-0.006, 0.005, 1]]\n",
      "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  ASSERT_TRUE(cal->accel && cal->accel->matrix);
  // Rows as written, every entry distinct: a transposed or reordered read fails.
  const double rows[3][3] = {{1.01, 0.002, -0.004}, {0.003, 0.99, 0.001}, {-0.006, 0.005, 1.0}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_DOUBLE_EQ((*cal->accel->matrix)(r, c), rows[r][c]) << r << "," << c;
  // format_tempcal writes back the same numbers, bit for bit, with the gyro tables.
  cal->gyro[2] = AxisTempcal{{0.5, -0.001}, 10.0, 40.0};
  const auto back = parse_tempcal(format_tempcal(*cal, "test"), "back.toml", &err);
  ASSERT_TRUE(back) << err;
  ASSERT_TRUE(back->accel && back->accel->matrix);
  EXPECT_EQ(*back->accel->matrix, *cal->accel->matrix);
  EXPECT_EQ(back->accel->offset_g, cal->accel->offset_g);
  ASSERT_TRUE(back->gyro[2]);
  const auto scaled = parse_tempcal(kAccelOnly, "cal.toml", &err);
  const auto scaled_back = parse_tempcal(format_tempcal(*scaled, ""), "b.toml", &err);
  ASSERT_TRUE(scaled_back) << err;
  EXPECT_EQ(scaled_back->accel->scale, scaled->accel->scale);
  EXPECT_EQ(scaled_back->accel->offset_g, scaled->accel->offset_g);
}

TEST(AccelCalFile, ImplausibleValuesNameFileLineKeyAndValue) {
  std::string e = refusal("# unit 7\n[accel]\noffset = [0.031, 0.35, 0.012]\nscale = [1, 1, 1]\n");
  EXPECT_NE(e.find("cal.toml:3: accel.offset[1]: 0.35 "), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nscale = [1, 0, 1]\n");
  EXPECT_NE(e.find("cal.toml:3: accel.scale[1]: 0 "), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nscale = [1, 1, -1.0]\n");
  EXPECT_NE(e.find("accel.scale[2]: -1 "), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nscale = [1.5, 1, 1]\n");
  EXPECT_NE(e.find("accel.scale[0]: 1.5 is outside [0.8, 1.2]"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [nan, 0, 0]\nscale = [1, 1, 1]\n");
  EXPECT_NE(e.find("accel.offset[0]: nan is not finite"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nmatrix = [[1, 0.3, 0], [0, 1, 0], [0, 0, 1]]\n");
  EXPECT_NE(e.find("accel.matrix[0][1]: 0.3 "), std::string::npos) << e;
}

TEST(AccelCalFile, MalformedSectionsAreRefused) {
  std::string e = refusal("[accel]\nscale = [1, 1, 1]\n");
  EXPECT_NE(e.find("accel.offset: missing"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\n");
  EXPECT_NE(e.find("accel.scale: missing"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0]\nscale = [1, 1, 1]\n");
  EXPECT_NE(e.find("accel.offset: expected an array of 3 numbers"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, \"a\"]\nscale = [1, 1, 1]\n");
  EXPECT_NE(e.find("accel.offset: expected"), std::string::npos) << e;
  e = refusal(
      "[accel]\noffset = [0, 0, 0]\nscale = [1, 1, 1]\nmatrix = [[1,0,0],[0,1,0],[0,0,1]]\n");
  EXPECT_NE(e.find("either scale or matrix"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nscale = [1, 1, 1]\nbias = 1\n");
  EXPECT_NE(e.find("accel.bias: unknown key"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nmatrix = [[1,0,0],[0,1],[0,0,1]]\n");
  EXPECT_NE(e.find("accel.matrix: expected a 3x3 array"), std::string::npos) << e;
}

// [accel] temp_c and [accel.temp]: the offset's drift round-trips bit for bit, and every
// refusal names file, line and key.
constexpr const char* kDrift =
    "[accel]\n"
    "offset = [0.031, -0.042, 0.012]\n"
    "scale = [1.003, 0.998, 1.012]\n"
    "temp_c = 24.6\n"
    "[accel.temp]\n"
    "x = [-0.0125, 0.0005]\n"
    "y = [0.0125, -0.0005]\n"
    "z = [-0.02, 0.0008, 1e-7]\n"
    "t_min = 0.0\n"
    "t_max = 50.0\n"
    "t_ref = 25.0\n";

TEST(AccelCalFile, OffsetDriftParsesAndRoundTrips) {
  std::string err;
  auto cal = parse_tempcal(kDrift, "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  ASSERT_TRUE(cal->accel && cal->accel->temp && cal->accel->temp_c);
  EXPECT_EQ(*cal->accel->temp_c, 24.6);
  const AccelTempcal& t = *cal->accel->temp;
  EXPECT_EQ(t.poly[0], (std::vector<double>{-0.0125, 0.0005}));
  EXPECT_EQ(t.poly[2], (std::vector<double>{-0.02, 0.0008, 1e-7}));
  EXPECT_EQ(t.t_min_c, 0.0);
  EXPECT_EQ(t.t_max_c, 50.0);
  EXPECT_EQ(t.t_ref_c, 25.0);
  // Numbers no short decimal holds, and a level trim beside: all read back the same.
  cal->accel->temp->poly[1] = {0.1 / 3.0, -1.0 / 7.0 * 1e-3};
  cal->accel->temp->t_min_c = 1.0 / 3.0;
  cal->accel->temp_c = 100.0 / 3.0;
  cal->level = LevelTrim{1.25, -0.4};
  const auto back = parse_tempcal(format_tempcal(*cal, "test"), "back.toml", &err);
  ASSERT_TRUE(back) << err;
  ASSERT_TRUE(back->accel && back->accel->temp);
  EXPECT_EQ(back->accel->temp->poly, cal->accel->temp->poly);
  EXPECT_EQ(back->accel->temp->t_min_c, cal->accel->temp->t_min_c);
  EXPECT_EQ(back->accel->temp->t_max_c, cal->accel->temp->t_max_c);
  EXPECT_EQ(back->accel->temp->t_ref_c, cal->accel->temp->t_ref_c);
  EXPECT_EQ(back->accel->temp_c, cal->accel->temp_c);
  EXPECT_EQ(back->accel->offset_g, cal->accel->offset_g);
  EXPECT_TRUE(back->level);
  // Without them nothing is invented.
  const auto plain =
      parse_tempcal(format_tempcal(*parse_tempcal(kAccelOnly, "a", &err), ""), "b", &err);
  ASSERT_TRUE(plain) << err;
  EXPECT_FALSE(plain->accel->temp);
  EXPECT_FALSE(plain->accel->temp_c);
}

TEST(AccelCalFile, OffsetDriftRefusalsNameFileLineAndKey) {
  const std::string head = "[accel]\noffset = [0, 0, 0]\nscale = [1, 1, 1]\n[accel.temp]\n";
  const std::string tail = "t_min = 0.0\nt_max = 50.0\nt_ref = 25.0\n";
  // 10 mg/degC on y, line 6: beyond the 4 mg/degC a real unit can have.
  std::string e = refusal(head + "x = [0, 0.0005]\ny = [0, 0.01]\nz = [0]\n" + tail);
  EXPECT_NE(e.find("cal.toml:6: accel.temp.y: 0.01 g/degC, the slope d'(T) at T = 0.00 degC, is "
                   "beyond +-0.004 g/degC"),
            std::string::npos)
      << e;
  // 3 mg/degC is plausible, but with an offset of 0.15 g the offset passes 0.2 g at 41.67
  // degC (first 0.5 degC step: 42).
  e = refusal(
      "[accel]\noffset = [0.15, 0, 0]\nscale = [1, 1, 1]\n[accel.temp]\n"
      "x = [0, 0.003]\ny = [0]\nz = [0]\n" +
      tail);
  EXPECT_NE(e.find("cal.toml:5: accel.temp.x: 0.201 g, the offset at T = 42.00 degC, is beyond "
                   "+-0.2 g"),
            std::string::npos)
      << e;
  e = refusal(head + "x = [nan, 0]\ny = [0]\nz = [0]\n" + tail);
  EXPECT_NE(e.find("cal.toml:5: accel.temp.x: coefficients must be finite"), std::string::npos)
      << e;
  e = refusal(head + "x = [0, 0, 0, 0, 0]\ny = [0]\nz = [0]\n" + tail);
  EXPECT_NE(e.find("accel.temp.x: expected an array of 1 to 4 numbers"), std::string::npos) << e;
  e = refusal(head + "x = [0]\ny = [0]\n" + tail);
  EXPECT_NE(e.find("accel.temp.z: missing"), std::string::npos) << e;
  e = refusal(head + "x = [0]\ny = [0]\nz = [0]\nt_min = 0.0\nt_max = 50.0\n");
  EXPECT_NE(e.find("accel.temp.t_ref: missing"), std::string::npos) << e;
  e = refusal(head + "x = [0]\ny = [0]\nz = [0]\nt_min = 0.0\nt_max = 50.0\nt_ref = 60.0\n");
  EXPECT_NE(e.find("cal.toml:10: accel.temp.t_ref: must be within [t_min, t_max]"),
            std::string::npos)
      << e;
  e = refusal(head + "x = [0]\ny = [0]\nz = [0]\nt_min = 50.0\nt_max = 0.0\nt_ref = 25.0\n");
  EXPECT_NE(e.find("accel.temp.t_min: must not exceed t_max"), std::string::npos) << e;
  e = refusal(head + "x = [0]\ny = [0]\nz = [0]\nslope = 1\n" + tail);
  EXPECT_NE(e.find("accel.temp.slope: unknown key"), std::string::npos) << e;
  e = refusal("[accel]\noffset = [0, 0, 0]\nscale = [1, 1, 1]\ntemp_c = nan\n");
  EXPECT_NE(e.find("cal.toml:4: accel.temp_c: "), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

// [level]: the installation's trim, both angles required, within +-20 deg; a file with
// only [level] is valid; the round trip keeps the numbers bit for bit.
TEST(LevelTrimFile, LevelOnlyFileAndRoundTrip) {
  std::string err;
  auto cal = parse_tempcal("[level]\nroll_deg = 1.25\npitch_deg = -0.5\n", "cal.toml", &err);
  ASSERT_TRUE(cal) << err;
  ASSERT_TRUE(cal->level);
  EXPECT_EQ(cal->level->roll_deg, 1.25);
  EXPECT_EQ(cal->level->pitch_deg, -0.5);
  EXPECT_FALSE(cal->any());
  EXPECT_FALSE(cal->accel);
  cal->level->roll_deg = 0.1 + 0.2;  // not a short decimal
  cal->accel = AccelCal{};
  const auto back = parse_tempcal(format_tempcal(*cal, "t"), "back.toml", &err);
  ASSERT_TRUE(back && back->level) << err;
  EXPECT_EQ(back->level->roll_deg, cal->level->roll_deg);
  EXPECT_EQ(back->level->pitch_deg, -0.5);
  EXPECT_TRUE(back->accel);
}

TEST(LevelTrimFile, RefusalsNameFileLineAndKey) {
  std::string e = refusal("[level]\nroll_deg = 1.0\n");
  EXPECT_NE(e.find("level.pitch_deg: missing"), std::string::npos) << e;
  e = refusal("[level]\npitch_deg = 1.0\n");
  EXPECT_NE(e.find("level.roll_deg: missing"), std::string::npos) << e;
  e = refusal("[level]\nroll_deg = 25.0\npitch_deg = 0.0\n");
  EXPECT_NE(e.find("cal.toml:2: level.roll_deg: "), std::string::npos) << e;
  e = refusal("[level]\nroll_deg = 0.0\npitch_deg = nan\n");
  EXPECT_NE(e.find("cal.toml:3: level.pitch_deg: "), std::string::npos) << e;
  e = refusal("[level]\nroll_deg = 0.0\npitch_deg = 0.0\nyaw_deg = 1.0\n");
  EXPECT_NE(e.find("level.yaw_deg: unknown key"), std::string::npos) << e;
}
