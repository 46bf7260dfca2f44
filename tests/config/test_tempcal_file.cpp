// SPDX-License-Identifier: MIT
// Tempcal TOML files: the format of the issue, errors, and the atomic write.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config.hpp"
#include "drivers/mpu6050/entry.hpp"
#include "replay.hpp"
#include "tempcal_file.hpp"

using namespace att;

TEST(TempcalFile, ParsesTheDocumentedExample) {
  std::string err;
  auto cal = parse_tempcal(
      "[gyro.x]\npoly = [0.177127, -0.0029455]   # c0, c1\nt_min = 16.0\nt_max = 71.0\n", "t.toml",
      &err);
  ASSERT_TRUE(cal) << err;
  ASSERT_TRUE(cal->gyro[0]);
  EXPECT_FALSE(cal->gyro[1]);  // a missing axis means no compensation on it
  EXPECT_FALSE(cal->gyro[2]);
  EXPECT_EQ(cal->gyro[0]->poly, (std::vector<double>{0.177127, -0.0029455}));
  EXPECT_DOUBLE_EQ(cal->gyro[0]->t_min_c, 16.0);
  EXPECT_DOUBLE_EQ(cal->gyro[0]->t_max_c, 71.0);
}

TEST(TempcalFile, RoundTripsThroughFormat) {
  Tempcal cal;
  cal.gyro[1] = AxisTempcal{{-0.497733, 0.0317333, 1e-5, -3e-7}, 0.5, 99.5};
  std::string err;
  auto back = parse_tempcal(format_tempcal(cal, "fitted by a test\nsecond line"), "f", &err);
  ASSERT_TRUE(back) << err;
  ASSERT_TRUE(back->gyro[1]);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(back->gyro[1]->poly[i], cal.gyro[1]->poly[i],
                1e-9 * std::fabs(cal.gyro[1]->poly[i]));
  EXPECT_DOUBLE_EQ(back->gyro[1]->t_max_c, 99.5);
}

TEST(TempcalFile, CoefficientsReadBackBitForBitAtTheExtremes) {
  // Whole-valued doubles past 2^63 print shortest as bare digits, which TOML would read
  // as an out-of-range integer; the largest finite double must not become inf.
  Tempcal cal;
  cal.gyro[0] =
      AxisTempcal{{1.7976931348623157e20, 8.0, -1e300, 1.7976931348623157e308}, 10.0, 20.0};
  cal.gyro[2] = AxisTempcal{{0.0, -0.0, 5e-324, 9007199254740993.0}, -40.0, 85.0};
  std::string err;
  const auto back = parse_tempcal(format_tempcal(cal, "extremes"), "f", &err);
  ASSERT_TRUE(back) << err;
  for (std::size_t axis : {0u, 2u}) {
    ASSERT_TRUE(back->gyro[axis]);
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_EQ(back->gyro[axis]->poly[i], cal.gyro[axis]->poly[i]) << axis << " c" << i;
  }
}

TEST(TempcalFile, ErrorsNameFileLineAndKey) {
  std::string err;
  EXPECT_FALSE(
      parse_tempcal("[gyro.x]\npoly = [1, 2, 3, 4, 5]\nt_min = 0\nt_max = 1\n", "t.toml", &err));
  EXPECT_NE(err.find("t.toml:2: gyro.x.poly"), std::string::npos) << err;
  EXPECT_FALSE(parse_tempcal("[gyro.x]\npoly = [1]\nt_min = 0\n", "t.toml", &err));
  EXPECT_NE(err.find("gyro.x.t_max: missing"), std::string::npos) << err;
  EXPECT_FALSE(parse_tempcal("[gyro.w]\npoly = [1]\nt_min = 0\nt_max = 1\n", "t.toml", &err));
  EXPECT_NE(err.find("gyro.w: unknown key"), std::string::npos) << err;
  EXPECT_FALSE(parse_tempcal("[gyro.x]\npoly = [\"a\"]\nt_min = 0\nt_max = 1\n", "t.toml", &err));
  EXPECT_NE(err.find("finite numbers"), std::string::npos) << err;
  EXPECT_FALSE(parse_tempcal("[gyro.x]\npoly = [1]\nt_min = 50\nt_max = 10\n", "t.toml", &err));
  EXPECT_NE(err.find("must not exceed"), std::string::npos) << err;
  EXPECT_FALSE(parse_tempcal("[gyro.x\n", "t.toml", &err));
  EXPECT_NE(err.find("t.toml:1"), std::string::npos) << err;
  EXPECT_FALSE(load_tempcal("/nonexistent/tc.toml", &err));
  EXPECT_NE(err.find("/nonexistent/tc.toml: cannot open"), std::string::npos) << err;
}

TEST(TempcalFile, AtomicWriteReplacesWholeAndLeavesNoTemporary) {
  char dir[] = "/tmp/att-tc-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/tempcal.toml";
  std::string err;
  ASSERT_TRUE(write_file_atomic(path, "old\n", &err)) << err;
  ASSERT_TRUE(write_file_atomic(path, "new content\n", &err)) << err;
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "new content\n");
  const auto entries = std::distance(std::filesystem::directory_iterator(dir), {});
  EXPECT_EQ(entries, 1) << "the target alone, no temporary left";
  // A directory that does not exist: clear error, nothing created.
  EXPECT_FALSE(write_file_atomic(std::string(dir) + "/no/such/dir/x.toml", "x", &err));
  EXPECT_NE(err.find("temporary file"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

// The configured tempcal is refused when b(T) leaves the configured gyro full scale or
// is not finite on its range; the error names the file, the axis and the temperature.
TEST(TempcalFile, ConfiguredTempcalBeyondTheGyroFullScaleIsRefused) {
  char dir[] = "/tmp/att-tc-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/tc.toml";
  std::string err;
  // b_y = 300 deg/s everywhere: beyond +-250 deg/s, inside +-2000 deg/s.
  ASSERT_TRUE(write_file_atomic(path,
                                "[gyro.x]\npoly = [0.1]\nt_min = 10.0\nt_max = 40.0\n"
                                "[gyro.y]\npoly = [300.0]\nt_min = 10.0\nt_max = 40.0\n",
                                &err))
      << err;
  Config cfg;
  cfg.tempcal.file = path;
  cfg.sensor.drivers.edit<Mpu6050Config>("mpu6050").gyro_range = GyroRange::dps2000;
  Tempcal cal;
  EXPECT_TRUE(load_configured_tempcal(cfg, &cal, &err)) << err;
  EXPECT_TRUE(cal.any());
  cfg.sensor.drivers.edit<Mpu6050Config>("mpu6050").gyro_range = GyroRange::dps250;
  EXPECT_FALSE(load_configured_tempcal(cfg, &cal, &err));
  EXPECT_FALSE(cal.any());
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("gyro.y"), std::string::npos) << err;
  EXPECT_NE(err.find("T = 10.00 degC"), std::string::npos) << err;
  EXPECT_NE(err.find("full scale 250"), std::string::npos) << err;
  // Finite coefficients whose value overflows on the range.
  ASSERT_TRUE(write_file_atomic(
      path, "[gyro.z]\npoly = [1e308, 1e308]\nt_min = 16.0\nt_max = 71.0\n", &err));
  cfg.sensor.drivers.edit<Mpu6050Config>("mpu6050").gyro_range = GyroRange::dps2000;
  EXPECT_FALSE(load_configured_tempcal(cfg, &cal, &err));
  EXPECT_NE(err.find("gyro.z"), std::string::npos) << err;
  EXPECT_NE(err.find("not finite"), std::string::npos) << err;
  EXPECT_NE(err.find("T = 16.00 degC"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}
