// SPDX-License-Identifier: MIT
// The IIO driver against a fake IIO tree: a temporary directory shaped like
// /sys/bus/iio/devices/iio:deviceN (Documentation/ABI/testing/sysfs-bus-iio) and a FIFO
// standing for /dev/iio:deviceN, with scans laid out as the ABI's in_*_type say. The
// attribute values are those inv_mpu6050 exports at +-2 g, +-2000 deg/s (accel scale
// 0.000598 m/s^2, anglvel 0.001064724 rad/s, temp offset 12420 and scale 2.941176 milli
// degC); the expectations come from the MPU-6050 datasheet (PS-MPU-6000A 6.1, 6.2, 6.4:
// 16384 LSB/g, 16.4 LSB/(deg/s), T = raw/340 + 36.53 degC), within the kernel's rounding of
// the scales. Buffer mode cannot be driven on the VM's kernel (no IRQ on i2c-stub, no
// hrtimer or sysfs trigger module in Debian's kernel): this tree is its test.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/clock.hpp"
#include "drivers/iio/iio_imu.hpp"
#include "drivers/iio/sysfs.hpp"

namespace att::test {
namespace {

namespace fs = std::filesystem;
using iio::IioConfig;
using iio::IioImu;
using iio::Mode;

// Datasheet sensitivities (PS-MPU-6000A rev 3.4, 6.1 and 6.2) and the temperature formula (6.4).
constexpr double kLsbPerG = 16384.0;  // AFS_SEL 0
constexpr double kLsbPerDps = 16.4;   // FS_SEL 3
double temp_c(double raw) { return raw / 340.0 + 36.53; }
// The kernel rounds the scales to micro (accel) and nano (anglvel) units: relative errors
// up to 1e-3 against the datasheet's figures (0.000598 / (9.80665 / 16384) = 0.99909;
// 0.001064724 rad/s against 1/16.4 deg/s = 1.0005).
constexpr double kScaleTol = 1.2e-3;

class FakeIioTree {
 public:
  FakeIioTree() {
    char tmpl[] = "/tmp/att-iio-XXXXXX";
    root_ = ::mkdtemp(tmpl);
    fs::create_directories(root_ / "sys");
    fs::create_directories(root_ / "dev");
  }
  ~FakeIioTree() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // An inv_mpu6050-shaped device as iio:deviceN; buffered: scan elements, a trigger and
  // a FIFO as the chardev.
  fs::path add_mpu6050(int n, bool buffered) {
    const fs::path d = dev(n);
    fs::create_directories(d);
    put(d / "name", "mpu6050\n");
    put(d / "in_accel_scale", "0.000598\n");
    put(d / "in_anglvel_scale", "0.001064724\n");
    put(d / "in_temp_offset", "12420\n");
    put(d / "in_temp_scale", "2.941176\n");
    put(d / "sampling_frequency", "50\n");
    for (const char* c : {"accel_x", "accel_y", "accel_z", "anglvel_x", "anglvel_y", "anglvel_z"})
      put(d / (std::string("in_") + c + "_raw"), "0\n");
    put(d / "in_temp_raw", "0\n");
    put(d / "in_accel_mount_matrix", "1, 0, 0; 0, 1, 0; 0, 0, 1\n");
    put(d / "in_anglvel_mount_matrix", "1, 0, 0; 0, 1, 0; 0, 0, 1\n");
    fs::create_directories(d / "device");
    if (buffered) {
      fs::create_directories(d / "scan_elements");
      fs::create_directories(d / "buffer");
      fs::create_directories(d / "trigger");
      put(d / "trigger" / "current_trigger", "mpu6050-dev" + std::to_string(n) + "\n");
      put(d / "buffer" / "enable", "0\n");
      put(d / "current_timestamp_clock", "realtime\n");
      // inv_mpu6050's scan: accel x y z (0..2), temp (3), anglvel x y z (4..6), timestamp (7);
      // be:s16/16>>0, the timestamp le:s64/64>>0.
      const char* names[] = {"accel_x",   "accel_y",   "accel_z",   "temp",
                             "anglvel_x", "anglvel_y", "anglvel_z", "timestamp"};
      for (int i = 0; i < 8; ++i) {
        const fs::path se = d / "scan_elements";
        put(se / (std::string("in_") + names[i] + "_en"), "0\n");
        put(se / (std::string("in_") + names[i] + "_index"), std::to_string(i) + "\n");
        put(se / (std::string("in_") + names[i] + "_type"),
            i == 7 ? "le:s64/64>>0\n" : "be:s16/16>>0\n");
      }
      // One more channel the driver does not read: it must be switched off.
      put(d / "scan_elements" / "in_magn_x_en", "1\n");
      ::mkfifo((root_ / "dev" / ("iio:device" + std::to_string(n))).c_str(), 0600);
    }
    return d;
  }
  fs::path dev(int n) const { return root_ / "sys" / ("iio:device" + std::to_string(n)); }
  IioConfig config(const std::string& device = "mpu6050") const {
    IioConfig c;
    c.device = device;
    c.devices_dir = (root_ / "sys").string();
    c.dev_dir = (root_ / "dev").string();
    return c;
  }
  void set_raw(int n, const std::vector<int>& v) {  // accel xyz, anglvel xyz, temp
    const char* c[] = {"accel_x",   "accel_y",   "accel_z", "anglvel_x",
                       "anglvel_y", "anglvel_z", "temp"};
    for (std::size_t i = 0; i < v.size(); ++i)
      rewrite(dev(n) / (std::string("in_") + c[i] + "_raw"), std::to_string(v[i]) + "\n");
  }
  static void put(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::trunc) << text;
  }
  // In place (the driver keeps the raw files open): the same inode, new bytes.
  static void rewrite(const fs::path& p, const std::string& text) {
    const int fd = ::open(p.c_str(), O_WRONLY | O_TRUNC);
    ASSERT_GE(fd, 0) << p;
    ASSERT_EQ(::write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ::close(fd);
  }
  static std::string read(const fs::path& p) {
    std::ifstream f(p);
    std::string s;
    std::getline(f, s);
    return s;
  }
  fs::path root() const { return root_; }

 private:
  fs::path root_;
};

// One scan of inv_mpu6050 laid out by hand from the ABI: seven big-endian s16 in index
// order (14 bytes), padding to 16 (the s64 is aligned to 8), the timestamp little-endian.
std::vector<std::uint8_t> scan_bytes(const std::vector<int>& be16, std::int64_t ts_ns) {
  std::vector<std::uint8_t> b;
  for (int v : be16) {
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    b.push_back(static_cast<std::uint8_t>(u >> 8));
    b.push_back(static_cast<std::uint8_t>(u & 0xFF));
  }
  b.push_back(0);
  b.push_back(0);
  const auto t = static_cast<std::uint64_t>(ts_ns);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(t >> (8 * i)));
  return b;
}

TEST(IioSysfs, ScanTypesOfTheAbiParse) {
  iio::ScanType t;
  ASSERT_TRUE(iio::parse_scan_type("be:s16/16>>0", &t));
  EXPECT_TRUE(t.big_endian);
  EXPECT_TRUE(t.is_signed);
  EXPECT_EQ(t.bits, 16u);
  EXPECT_EQ(t.bytes(), 2u);
  ASSERT_TRUE(iio::parse_scan_type("le:s12/16>>4", &t));  // e.g. a 12-bit accelerometer
  const std::uint8_t b[2] = {0xF0, 0xFF};                 // 0xFFF0 >> 4 = 0xFFF: -1 in 12 bits
  EXPECT_EQ(iio::decode_element(t, b), -1);
  const std::uint8_t c[2] = {0x00, 0x7F};  // 0x7F00 >> 4 = 0x7F0 = 2032
  EXPECT_EQ(iio::decode_element(t, c), 2032);
  ASSERT_TRUE(iio::parse_scan_type("le:u10/16X1>>0", &t));
  EXPECT_FALSE(t.is_signed);
  EXPECT_FALSE(iio::parse_scan_type("le:s16/16X3>>0", &t));
  EXPECT_FALSE(iio::parse_scan_type("xe:s16/16>>0", &t));
  EXPECT_FALSE(iio::parse_scan_type("le:s16/12>>0", &t));
  EXPECT_FALSE(iio::parse_scan_type("le:s16/16", &t));
}

TEST(IioImuRaw, GivenDatasheetCounts_ThenGDegPerSecondAndDegC) {
  FakeIioTree tree;
  tree.add_mpu6050(0, false);
  // 1 g on z, 0.5 g on -x; 100 deg/s about x, -50 about y; raw temperature -4964.
  tree.set_raw(0, {-8192, 0, 16384, 1640, -820, 0, -4964});
  ManualClock clock(10.0);
  IioImu imu(clock, tree.config());
  ASSERT_TRUE(imu.init()) << imu.last_error();
  EXPECT_EQ(imu.mode(), Mode::raw);
  EXPECT_DOUBLE_EQ(imu.sample_rate_hz(), 50.0);
  clock.advance(0.01);
  SensorBatch b;
  imu.read(&b);
  ASSERT_EQ(b.status, SensorStatus::ok);
  ASSERT_EQ(b.size, 1u);
  const ImuSample& s = b.samples[0];
  EXPECT_NEAR(s.accel_g.x(), -8192 / kLsbPerG, 0.5 * kScaleTol);
  EXPECT_NEAR(s.accel_g.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.accel_g.z(), 1.0, kScaleTol);
  EXPECT_NEAR(s.gyro_dps.x(), 1640 / kLsbPerDps, 100 * kScaleTol);
  EXPECT_NEAR(s.gyro_dps.y(), -820 / kLsbPerDps, 50 * kScaleTol);
  EXPECT_NEAR(s.temp_c, temp_c(-4964), 0.005);  // 21.93 degC
  EXPECT_DOUBLE_EQ(s.t_s, 10.01);
  // A new value in the open file is read at the next read (pread from offset 0).
  tree.set_raw(0, {0, 0, -16384});
  imu.read(&b);
  ASSERT_EQ(b.size, 1u);
  EXPECT_NEAR(b.samples[0].accel_g.z(), -1.0, kScaleTol);
  EXPECT_EQ(imu.counters().samples, 2u);
}

// An asymmetric mount matrix (a 90 deg turn, M != M^T): device = M * sensor
// (Documentation/devicetree/bindings/iio/mount-matrix.txt). Sensor +x (1 g) comes out on
// device -y; the transpose would put it on +y. The gyro's matrix is applied on its own.
TEST(IioImuRaw, GivenAsymmetricMountMatrix_ThenSampleIsInTheDriversFrame) {
  FakeIioTree tree;
  const fs::path d = tree.add_mpu6050(0, false);
  FakeIioTree::put(d / "in_accel_mount_matrix", "0, 1, 0; -1, 0, 0; 0, 0, 1\n");
  FakeIioTree::put(d / "in_anglvel_mount_matrix", "1, 0, 0; 0, 0, -1; 0, 1, 0\n");
  tree.set_raw(0, {16384, 0, 0, 0, 1640, 0, 0});
  ManualClock clock;
  IioImu imu(clock, tree.config("iio:device0"));
  ASSERT_TRUE(imu.init()) << imu.last_error();
  SensorBatch b;
  imu.read(&b);
  ASSERT_EQ(b.size, 1u);
  EXPECT_NEAR(b.samples[0].accel_g.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.samples[0].accel_g.y(), -1.0, kScaleTol);
  EXPECT_NEAR(b.samples[0].accel_g.z(), 0.0, 1e-12);
  // Sensor gyro +y 100 deg/s -> device z (row 3 is 0, 1, 0).
  EXPECT_NEAR(b.samples[0].gyro_dps.y(), 0.0, 1e-12);
  EXPECT_NEAR(b.samples[0].gyro_dps.z(), 100.0, 100 * kScaleTol);
}

TEST(IioImuRaw, GivenPerChannelScaleAndOffset_ThenTheyWinOverTheTypes) {
  FakeIioTree tree;
  const fs::path d = tree.add_mpu6050(0, false);
  FakeIioTree::put(d / "in_accel_z_scale", "0.001\n");  // 1 mm/s^2 per count on z only
  FakeIioTree::put(d / "in_accel_z_offset", "-1000\n");
  tree.set_raw(0, {0, 0, 10806, 0, 0, 0, 0});
  ManualClock clock;
  IioImu imu(clock, tree.config());
  ASSERT_TRUE(imu.init()) << imu.last_error();
  SensorBatch b;
  imu.read(&b);
  ASSERT_EQ(b.size, 1u);
  // (10806 - 1000) * 0.001 m/s^2 = 9.806 m/s^2 = 0.99993 g.
  EXPECT_NEAR(b.samples[0].accel_g.z(), 9.806 / 9.80665, 1e-9);
}

TEST(IioImuRaw, GivenTwoDevices_ThenTheFirstWithTheNameIsUsed) {
  FakeIioTree tree;
  tree.add_mpu6050(0, false);
  FakeIioTree::put(tree.dev(0) / "name", "icm42600\n");
  tree.add_mpu6050(2, false);
  // The chip's device (here the tree's sys/, the IIO devices' parent) with its driver.
  fs::create_directory_symlink("../bus/i2c/drivers/inv-mpu6050-i2c",
                               tree.root() / "sys" / "driver");
  ManualClock clock;
  IioImu imu(clock, tree.config("mpu6050"));
  ASSERT_TRUE(imu.init()) << imu.last_error();
  EXPECT_EQ(std::string(imu.device_dir()), tree.dev(2).string());
  SensorInfoTable info;
  imu.info(&info);
  ASSERT_GE(info.entries().size(), 5u);
  EXPECT_EQ(std::string(info.entries()[0].text.data()), tree.dev(2).string());
  EXPECT_EQ(std::string(info.entries()[1].text.data()), "mpu6050");
  EXPECT_EQ(std::string(info.entries()[2].text.data()), "raw");
  EXPECT_EQ(std::string(info.entries()[3].text.data()), "inv-mpu6050-i2c");
  EXPECT_EQ(std::string(info.entries()[4].text.data()),
            "accel_x,accel_y,accel_z,anglvel_x,anglvel_y,anglvel_z,temp");
}

struct BadTree {
  const char* name;  // the test's name
  const char* file;  // removed (text empty) or rewritten
  const char* text;
  const char* expect;  // in the error, beside the file's path
};

class IioImuBadTree : public ::testing::TestWithParam<BadTree> {};

TEST_P(IioImuBadTree, ThenInitFailsNamingTheFile) {
  const BadTree& p = GetParam();
  FakeIioTree tree;
  const fs::path d = tree.add_mpu6050(0, false);
  if (p.text[0] == '\0')
    fs::remove(d / p.file);
  else
    FakeIioTree::put(d / p.file, p.text);
  ManualClock clock;
  IioImu imu(clock, tree.config());
  EXPECT_FALSE(imu.init());
  const std::string err(imu.last_error());
  EXPECT_NE(err.find((d / p.file).string()), std::string::npos) << err;
  EXPECT_NE(err.find(p.expect), std::string::npos) << err;
  EXPECT_EQ(imu.state(), IioImu::State::stopped);
}

INSTANTIATE_TEST_SUITE_P(
    Files, IioImuBadTree,
    ::testing::Values(
        BadTree{"MissingChannel", "in_anglvel_y_raw", "", "missing"},
        BadTree{"MissingScale", "in_accel_scale", "", "missing"},
        BadTree{"ScaleNotANumber", "in_accel_scale", "fast\n", "not a non-zero number"},
        BadTree{"ZeroScale", "in_anglvel_scale", "0\n", "not a non-zero number"},
        BadTree{"MatrixTwoRows", "in_accel_mount_matrix", "1, 0, 0; 0, 1, 0\n", "3x3"}),
    [](const ::testing::TestParamInfo<BadTree>& i) { return std::string(i.param.name); });

TEST(IioImuLookup, GivenNoSuchDevice_ThenTheErrorSaysWhereItLooked) {
  FakeIioTree tree;
  ManualClock clock;
  IioImu imu(clock, tree.config("bmi160"));
  EXPECT_FALSE(imu.init());
  const std::string err(imu.last_error());
  EXPECT_NE(err.find("bmi160"), std::string::npos) << err;
  EXPECT_NE(err.find((tree.root() / "sys").string()), std::string::npos) << err;
}

// Unbound (the kernel's raw files then fail; here they read empty), the device is a
// fault after fault_after reads; while it is gone the look-up backs off; it comes back
// under another number and the driver finds it by name and runs again.
TEST(IioImuRecovery, GivenDeviceDisappears_ThenFaultThenRecoversWhenItIsBack) {
  FakeIioTree tree;
  tree.add_mpu6050(0, false);
  tree.set_raw(0, {0, 0, 16384});
  ManualClock clock;
  IioConfig cfg = tree.config();
  cfg.fault_after = 3;
  cfg.recovery = {0.01, 0.08};
  IioImu imu(clock, cfg);
  ASSERT_TRUE(imu.init()) << imu.last_error();
  SensorBatch b;
  imu.read(&b);
  ASSERT_EQ(b.status, SensorStatus::ok);
  // The driver goes: its files are emptied in place, then its directory is removed.
  tree.set_raw(0, {});
  FakeIioTree::rewrite(tree.dev(0) / "in_accel_x_raw", "");
  for (int i = 0; i < 2; ++i) {
    clock.advance(0.005);
    imu.read(&b);
    EXPECT_EQ(b.status, SensorStatus::bus_error);
    EXPECT_EQ(b.flags & kFlagSensorFault, 0u);
  }
  fs::remove_all(tree.dev(0));
  clock.advance(0.005);
  imu.read(&b);
  EXPECT_EQ(b.status, SensorStatus::reinitialising);
  EXPECT_NE(b.flags & kFlagSensorFault, 0u);
  EXPECT_EQ(imu.counters().faults, 1u);
  EXPECT_NE(std::string(imu.last_error()).find("accel_x"), std::string::npos);
  // Gone: each failed look-up waits 10, 20, 40, then 80 ms (the cap) for the next.
  for (int i = 0; i < 100; ++i) {
    clock.advance(0.007);
    imu.read(&b);
    EXPECT_EQ(b.status, SensorStatus::reinitialising);
  }
  // Reads every 7 ms over 0.7 s; due at 0, 10, 30, 70, 150, 230, ... ms after the
  // previous attempt's read, each taken by the next read: at 7, 21, 42, 84, 168, 252, 336,
  // 420, 504, 588 and 672 ms: 11.
  EXPECT_EQ(imu.counters().reopens, 11u);
  EXPECT_EQ(imu.counters().recoveries, 0u);
  // Back as iio:device3.
  tree.add_mpu6050(3, false);
  tree.set_raw(3, {0, 16384, 0});
  bool back = false;
  for (int i = 0; i < 20 && !back; ++i) {
    clock.advance(0.005);
    imu.read(&b);
    back = b.status == SensorStatus::ok;
  }
  ASSERT_TRUE(back);
  EXPECT_EQ(b.flags & kFlagSensorFault, 0u);
  EXPECT_NEAR(b.samples[0].accel_g.y(), 1.0, kScaleTol);
  EXPECT_EQ(imu.counters().recoveries, 1u);
  EXPECT_EQ(std::string(imu.device_dir()), tree.dev(3).string());
}

class IioImuBuffer : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tree_.add_mpu6050(0, true);
    // The test holds the FIFO's write end (non-blocking open of the read end first).
    fifo_ = (tree_.root() / "dev" / "iio:device0").string();
    reader_ = ::open(fifo_.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(reader_, 0);
    writer_ = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
    ASSERT_GE(writer_, 0);
  }
  void TearDown() override {
    ::close(writer_);
    ::close(reader_);
  }
  void write_bytes(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::write(writer_, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  }

  FakeIioTree tree_;
  fs::path dir_;
  std::string fifo_;
  int reader_ = -1;
  int writer_ = -1;
  ManualClock clock_{5.0};
};

TEST_F(IioImuBuffer, GivenScans_ThenEveryOneIsDeliveredDatedByItsTimestamp) {
  IioConfig cfg = tree_.config();
  cfg.mode = Mode::automatic;  // the trigger is set: buffer
  IioImu imu(clock_, cfg);
  ASSERT_TRUE(imu.init()) << imu.last_error();
  EXPECT_EQ(imu.mode(), Mode::buffer);
  // What init() wrote: our scan elements on, the stranger off, monotonic stamps, buffer on.
  const fs::path se = dir_ / "scan_elements";
  EXPECT_EQ(FakeIioTree::read(se / "in_accel_x_en"), "1");
  EXPECT_EQ(FakeIioTree::read(se / "in_anglvel_z_en"), "1");
  EXPECT_EQ(FakeIioTree::read(se / "in_temp_en"), "1");
  EXPECT_EQ(FakeIioTree::read(se / "in_timestamp_en"), "1");
  EXPECT_EQ(FakeIioTree::read(se / "in_magn_x_en"), "0");
  EXPECT_EQ(FakeIioTree::read(dir_ / "current_timestamp_clock"), "monotonic");
  EXPECT_EQ(FakeIioTree::read(dir_ / "buffer" / "enable"), "1");

  SensorBatch b;
  imu.read(&b);  // nothing yet
  EXPECT_EQ(b.status, SensorStatus::ok);
  EXPECT_EQ(b.size, 0u);
  // Index order: accel x y z, temp, anglvel x y z. 20 ms apart (50 Hz).
  const std::int64_t t0 = 7'000'000'000;
  std::vector<std::uint8_t> bytes = scan_bytes({0, 8192, 16384, -4964, 0, 0, -1640}, t0);
  const auto second = scan_bytes({0, 0, -16384, 1836, 820, 0, 0}, t0 + 20'000'000);
  ASSERT_EQ(bytes.size(), 24u);  // 14 bytes of s16, padding to 16, the s64
  bytes.insert(bytes.end(), second.begin(), second.end());
  write_bytes(bytes);
  imu.read(&b);
  ASSERT_EQ(b.status, SensorStatus::ok);
  ASSERT_EQ(b.size, 2u);
  EXPECT_DOUBLE_EQ(b.samples[0].t_s, 7.0);
  EXPECT_DOUBLE_EQ(b.samples[1].t_s, 7.02);
  EXPECT_NEAR(b.samples[0].accel_g.y(), 0.5, 0.5 * kScaleTol);
  EXPECT_NEAR(b.samples[0].accel_g.z(), 1.0, kScaleTol);
  EXPECT_NEAR(b.samples[0].temp_c, temp_c(-4964), 0.005);
  EXPECT_NEAR(b.samples[0].gyro_dps.z(), -100.0, 100 * kScaleTol);
  EXPECT_NEAR(b.samples[1].accel_g.z(), -1.0, kScaleTol);
  EXPECT_NEAR(b.samples[1].temp_c, temp_c(1836), 0.005);  // 41.93 degC
  EXPECT_NEAR(b.samples[1].gyro_dps.x(), 50.0, 50 * kScaleTol);
  EXPECT_EQ(b.flags & kFlagSamplesLost, 0u);
  EXPECT_EQ(imu.counters().samples, 2u);
}

TEST_F(IioImuBuffer, GivenAScanSplitAcrossReads_ThenItIsKeptAndCompleted) {
  IioImu imu(clock_, tree_.config());
  ASSERT_TRUE(imu.init()) << imu.last_error();
  const auto s = scan_bytes({0, 0, 16384, 0, 0, 0, 0}, 1'000'000'000);
  write_bytes({s.begin(), s.begin() + 10});
  SensorBatch b;
  imu.read(&b);
  EXPECT_EQ(b.size, 0u);
  write_bytes({s.begin() + 10, s.end()});
  imu.read(&b);
  ASSERT_EQ(b.size, 1u);
  EXPECT_NEAR(b.samples[0].accel_g.z(), 1.0, kScaleTol);
  EXPECT_DOUBLE_EQ(b.samples[0].t_s, 1.0);
}

// The kernel's buffer full drops scans: a gap of 4 periods in the stamps held 3.
TEST_F(IioImuBuffer, GivenATimestampGap_ThenTheLostScansAreCountedAndFlagged) {
  IioImu imu(clock_, tree_.config());
  ASSERT_TRUE(imu.init()) << imu.last_error();
  std::vector<std::uint8_t> bytes;
  for (std::int64_t k : {0, 1, 5, 6}) {
    const auto s = scan_bytes({0, 0, 16384, 0, 0, 0, 0}, k * 20'000'000);
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  write_bytes(bytes);
  SensorBatch b;
  imu.read(&b);
  ASSERT_EQ(b.size, 4u);
  EXPECT_NE(b.flags & kFlagSamplesLost, 0u);
  EXPECT_EQ(b.lost, 3u);
  EXPECT_EQ(imu.counters().overruns, 1u);
  EXPECT_EQ(imu.counters().lost_samples, 3u);
  write_bytes(scan_bytes({0, 0, 16384, 0, 0, 0, 0}, 7 * 20'000'000));
  imu.read(&b);
  ASSERT_EQ(b.size, 1u);
  EXPECT_EQ(b.flags & kFlagSamplesLost, 0u);
}

TEST_F(IioImuBuffer, GivenAScanTypeThatIsNoType_ThenInitNamesTheFile) {
  FakeIioTree::put(dir_ / "scan_elements" / "in_anglvel_y_type", "be:s16\n");
  IioImu imu(clock_, tree_.config());
  EXPECT_FALSE(imu.init());
  const std::string err(imu.last_error());
  EXPECT_NE(err.find("in_anglvel_y_type"), std::string::npos) << err;
}

TEST_F(IioImuBuffer, GivenRawModeAsked_ThenTheBufferIsLeftAlone) {
  IioConfig cfg = tree_.config();
  cfg.mode = Mode::raw;
  IioImu imu(clock_, cfg);
  ASSERT_TRUE(imu.init()) << imu.last_error();
  EXPECT_EQ(imu.mode(), Mode::raw);
  EXPECT_EQ(FakeIioTree::read(dir_ / "buffer" / "enable"), "0");
}

}  // namespace
}  // namespace att::test
