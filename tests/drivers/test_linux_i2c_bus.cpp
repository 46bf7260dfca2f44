// SPDX-License-Identifier: MIT
// LinuxI2cBus against a fake i2c-dev adapter.
//
// This executable defines ioctl() itself. Calls from att_drivers and from libi2c.so
// (linked with ENABLE_EXPORTS) resolve to it; it answers the I2C requests (I2C_SLAVE,
// I2C_FUNCS, I2C_SMBUS, I2C_RDWR) for one fd that refers to a temporary file, forwarding
// the bytes to a simulated MPU-6050, and passes everything else to the real ioctl.
// So open() is real and only the adapter is fake. What this cannot show is a real
// kernel adapter's timing and NACK behaviour: that is left to the VM end-to-end tests
// (i2c-stub or a real board). On 32-bit targets built with _TIME_BITS=64, glibc routes
// ioctl to __ioctl_time64 and this fake would need to define that symbol too.
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "drivers/linux_i2c_bus.hpp"
#include "harness.hpp"

namespace {

struct FakeAdapter {
  bool active = false;
  dev_t dev = 0;
  ino_t ino = 0;
  unsigned long funcs = 0;
  int fail_errno = 0;        // every data transfer fails with this errno
  int slave_errno = 0;       // I2C_SLAVE fails with this errno (EBUSY: a kernel driver)
  long slave = -1;           // address set with I2C_SLAVE
  att::Bus* chip = nullptr;  // where the bytes go
  int smbus_calls = 0;
  int rdwr_calls = 0;
  int rdwr_last_nmsgs = 0;
  bool rdwr_read_had_write_first = false;
};
FakeAdapter g_fake;

using IoctlFn = int (*)(int, unsigned long, ...);

int real_ioctl(int fd, unsigned long request, void* arg) {
  static IoctlFn real = [] {
    void* sym = dlsym(RTLD_NEXT, "ioctl");
    IoctlFn fn = nullptr;
    std::memcpy(&fn, &sym, sizeof fn);
    return fn;
  }();
  return real(fd, request, arg);
}

bool is_fake_fd(int fd) {
  if (!g_fake.active) return false;
  struct stat st {};
  if (fstat(fd, &st) != 0) return false;
  return st.st_dev == g_fake.dev && st.st_ino == g_fake.ino;
}

int fail_with(int err) {
  errno = err;
  return -1;
}

int fake_smbus(i2c_smbus_ioctl_data* a) {
  ++g_fake.smbus_calls;
  if (g_fake.fail_errno) return fail_with(g_fake.fail_errno);
  if (a->read_write == I2C_SMBUS_READ && a->size == I2C_SMBUS_I2C_BLOCK_DATA) {
    std::size_t len = a->data->block[0];
    if (len > I2C_SMBUS_BLOCK_MAX) return fail_with(EINVAL);
    att::BusError e = g_fake.chip->read_block(a->command, &a->data->block[1], len);
    return e.ok() ? 0 : fail_with(e.errno_value);
  }
  if (a->read_write == I2C_SMBUS_WRITE && a->size == I2C_SMBUS_BYTE_DATA) {
    att::BusError e = g_fake.chip->write_reg(a->command, a->data->byte);
    return e.ok() ? 0 : fail_with(e.errno_value);
  }
  return fail_with(EOPNOTSUPP);
}

int fake_rdwr(i2c_rdwr_ioctl_data* x) {
  ++g_fake.rdwr_calls;
  g_fake.rdwr_last_nmsgs = static_cast<int>(x->nmsgs);
  if (g_fake.fail_errno) return fail_with(g_fake.fail_errno);
  for (unsigned i = 0; i < x->nmsgs; ++i) {
    if (x->msgs[i].addr != g_fake.slave) return fail_with(ENXIO);
  }
  if (x->nmsgs == 2 && x->msgs[0].flags == 0 && x->msgs[0].len == 1 &&
      x->msgs[1].flags == I2C_M_RD) {
    g_fake.rdwr_read_had_write_first = true;
    att::BusError e = g_fake.chip->read_block(x->msgs[0].buf[0], x->msgs[1].buf, x->msgs[1].len);
    return e.ok() ? 2 : fail_with(e.errno_value);
  }
  if (x->nmsgs == 1 && x->msgs[0].flags == 0 && x->msgs[0].len == 2) {
    att::BusError e = g_fake.chip->write_reg(x->msgs[0].buf[0], x->msgs[0].buf[1]);
    return e.ok() ? 1 : fail_with(e.errno_value);
  }
  return fail_with(EOPNOTSUPP);
}

}  // namespace

extern "C" int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  if (!is_fake_fd(fd)) return real_ioctl(fd, request, arg);
  switch (request) {
    case I2C_SLAVE:
      if (g_fake.slave_errno) return fail_with(g_fake.slave_errno);
      g_fake.slave = static_cast<long>(reinterpret_cast<std::uintptr_t>(arg));
      return 0;
    case I2C_FUNCS: *static_cast<unsigned long*>(arg) = g_fake.funcs; return 0;
    case I2C_SMBUS: return fake_smbus(static_cast<i2c_smbus_ioctl_data*>(arg));
    case I2C_RDWR: return fake_rdwr(static_cast<i2c_rdwr_ioctl_data*>(arg));
    default: return fail_with(ENOTTY);
  }
}

namespace att::test {
namespace {

class LinuxI2cBusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/att-fake-i2c-XXXXXX";
    int fd = mkstemp(tmpl);
    ASSERT_GE(fd, 0);
    path_ = tmpl;
    struct stat st {};
    ASSERT_EQ(fstat(fd, &st), 0);
    ::close(fd);
    g_fake = FakeAdapter{};
    g_fake.dev = st.st_dev;
    g_fake.ino = st.st_ino;
    g_fake.active = true;
    g_fake.chip = &chip_;
    ASSERT_TRUE(chip_.write_reg(0x6B, 0x01).ok());  // awake, so data registers are live
  }
  void TearDown() override {
    g_fake.active = false;
    ::unlink(path_.c_str());
  }
  std::unique_ptr<LinuxI2cBus> open_bus(bool force_rdwr = false) {
    LinuxI2cParams p;
    p.device = path_;
    p.address = 0x68;
    p.force_rdwr = force_rdwr;
    std::string err;
    auto bus = LinuxI2cBus::open(p, &err);
    EXPECT_TRUE(bus) << err;
    return bus;
  }

  std::string path_;
  ManualClock clock_;
  sim::Mpu6050Sim chip_{clock_, quiet_scenario()};
};

constexpr unsigned long kSmbusFuncs =
    I2C_FUNC_SMBUS_READ_I2C_BLOCK | I2C_FUNC_SMBUS_WRITE_BYTE_DATA | I2C_FUNC_SMBUS_BYTE_DATA;

TEST(LinuxI2cBusOpen, GivenNonexistentDevice_ThenErrorNamesDeviceAndErrnoText) {
  LinuxI2cParams p;
  p.device = "/nonexistent/i2c-9";
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open(p, &err));
  EXPECT_TRUE(contains(err, "/nonexistent/i2c-9")) << err;
  EXPECT_TRUE(contains(err, std::strerror(ENOENT))) << err;
}

TEST(LinuxI2cBusOpen, GivenCharDeviceThatIsNotI2c_ThenI2cSlaveErrorNamesIt) {
  LinuxI2cParams p;
  p.device = "/dev/null";  // the real kernel answers I2C_SLAVE with ENOTTY
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open(p, &err));
  EXPECT_TRUE(contains(err, "I2C_SLAVE")) << err;
  EXPECT_TRUE(contains(err, "/dev/null")) << err;
  EXPECT_TRUE(contains(err, std::strerror(ENOTTY))) << err;
}

TEST(LinuxI2cBusOpen, GivenNodeThatIsNoAdapter_ThenOpenWhenPresentStillRefusesIt) {
  LinuxI2cParams p;
  p.device = "/dev/null";  // there, but no adapter: a setup error, not a late module
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open_when_present(p, &err));
  EXPECT_TRUE(contains(err, "I2C_SLAVE")) << err;
}

// An adapter whose node appears after start-up (module loaded late): the bus fails each
// transfer with the open's errno until the node is there, then works without a restart.
TEST_F(LinuxI2cBusTest, GivenAdapterAbsentAtOpen_ThenTransfersFailUntilItAppears) {
  g_fake.funcs = kSmbusFuncs | I2C_FUNC_I2C;
  const std::string later = path_ + ".late";
  LinuxI2cParams p;
  p.device = later;
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open(p, &err));  // open() alone still refuses it
  err.clear();
  auto bus = LinuxI2cBus::open_when_present(p, &err);
  ASSERT_TRUE(bus);
  EXPECT_FALSE(bus->present());
  EXPECT_TRUE(contains(err, later)) << err;
  EXPECT_TRUE(contains(err, std::strerror(ENOENT))) << err;
  std::uint8_t b[14] = {};
  BusError e = bus->read_block(0x3B, b, 14);
  EXPECT_EQ(e.errno_value, ENOENT);
  EXPECT_TRUE(contains(e.message(), later)) << e.message();
  EXPECT_EQ(bus->write_reg(0x1B, 0x18).errno_value, ENOENT);
  EXPECT_EQ(g_fake.smbus_calls, 0);
  // The node appears (the fake adapter answers for this inode).
  ASSERT_EQ(::rename(path_.c_str(), later.c_str()), 0);
  path_ = later;  // TearDown unlinks it
  ASSERT_TRUE(bus->read_block(0x3B, b, 14).ok());
  EXPECT_TRUE(bus->present());
  EXPECT_EQ(g_fake.slave, 0x68);
  EXPECT_EQ((b[4] << 8) | b[5], 16384);  // +1 g on chip Z at +-2 g
  ASSERT_TRUE(bus->write_reg(0x1B, 0x18).ok());
  EXPECT_EQ(chip_.peek(0x1B), 0x18);
}

TEST_F(LinuxI2cBusTest, GivenSmbusAdapter_ThenBlockReadAndByteWriteUseSmbus) {
  g_fake.funcs = kSmbusFuncs | I2C_FUNC_I2C;
  auto bus = open_bus();
  ASSERT_TRUE(bus);
  EXPECT_EQ(g_fake.slave, 0x68);
  EXPECT_TRUE(bus->uses_smbus_block_read());
  std::uint8_t b[14] = {};
  ASSERT_TRUE(bus->read_block(0x3B, b, 14).ok());
  EXPECT_EQ((b[4] << 8) | b[5], 16384);  // +1 g on chip Z at +-2 g
  ASSERT_TRUE(bus->write_reg(0x1B, 0x18).ok());
  EXPECT_EQ(chip_.peek(0x1B), 0x18);
  EXPECT_EQ(g_fake.smbus_calls, 2);
  EXPECT_EQ(g_fake.rdwr_calls, 0);
}

TEST_F(LinuxI2cBusTest, GivenPlainI2cAdapter_ThenRdwrWithRepeatedStart) {
  g_fake.funcs = I2C_FUNC_I2C;
  auto bus = open_bus();
  ASSERT_TRUE(bus);
  EXPECT_FALSE(bus->uses_smbus_block_read());
  std::uint8_t b[14] = {};
  ASSERT_TRUE(bus->read_block(0x3B, b, 14).ok());
  EXPECT_EQ((b[4] << 8) | b[5], 16384);
  EXPECT_EQ(g_fake.rdwr_last_nmsgs, 2);  // write reg + read in one transfer
  EXPECT_TRUE(g_fake.rdwr_read_had_write_first);
  ASSERT_TRUE(bus->write_reg(0x1C, 0x08).ok());
  EXPECT_EQ(chip_.peek(0x1C), 0x08);
  EXPECT_EQ(g_fake.rdwr_calls, 2);
  EXPECT_EQ(g_fake.smbus_calls, 0);
}

TEST_F(LinuxI2cBusTest, GivenForceRdwr_ThenRdwrEvenWithSmbus) {
  g_fake.funcs = kSmbusFuncs | I2C_FUNC_I2C;
  auto bus = open_bus(true);
  ASSERT_TRUE(bus);
  std::uint8_t b[2] = {};
  ASSERT_TRUE(bus->read_block(0x75, b, 1).ok());
  EXPECT_EQ(b[0], 0x68);
  EXPECT_EQ(g_fake.rdwr_calls, 1);
  EXPECT_EQ(g_fake.smbus_calls, 0);
}

TEST_F(LinuxI2cBusTest, GivenAdapterWithoutBlockReadOrI2c_ThenOpenRefusesClearly) {
  g_fake.funcs = I2C_FUNC_SMBUS_BYTE_DATA;
  LinuxI2cParams p;
  p.device = path_;
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open(p, &err));
  EXPECT_TRUE(contains(err, "neither")) << err;
  EXPECT_TRUE(contains(err, path_)) << err;
}

TEST_F(LinuxI2cBusTest, GivenNack_ThenErrorTextNamesTransferDeviceAddressErrno) {
  g_fake.funcs = kSmbusFuncs;
  auto bus = open_bus();
  ASSERT_TRUE(bus);
  g_fake.fail_errno = EREMOTEIO;
  std::uint8_t b[14];
  BusError e = bus->read_block(0x3B, b, 14);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.errno_value, EREMOTEIO);
  EXPECT_EQ(e.message(),
            "read 14 bytes at 0x3B from " + path_ + " addr 0x68: " + std::strerror(EREMOTEIO));
  BusError w = bus->write_reg(0x6B, 0x80);
  EXPECT_EQ(w.message(),
            "write 0x80 to 0x6B on " + path_ + " addr 0x68: " + std::strerror(EREMOTEIO));
}

TEST_F(LinuxI2cBusTest, GivenDriverOverLinuxBus_ThenInitAndSamples) {
  for (unsigned long funcs : {kSmbusFuncs, static_cast<unsigned long>(I2C_FUNC_I2C)}) {
    g_fake.funcs = funcs;
    auto bus = open_bus();
    ASSERT_TRUE(bus);
    Mpu6050Config c;
    c.accel_range = AccelRange::g4;
    Mpu6050 driver(*bus, clock_, c);
    ASSERT_TRUE(driver.init()) << driver.last_error();
    clock_.advance(0.005);
    Mpu6050Reading r = driver.read_chip();
    ASSERT_EQ(r.status, SensorStatus::ok);
    EXPECT_EQ(r.raw.accel[2], 8192);  // 1 g at +-4 g
  }
}

// A kernel driver bound to the address (inv-mpu6050-i2c): i2c-dev answers I2C_SLAVE with
// EBUSY, and the refusal names the driver from /sys/bus/i2c/devices/7-0068/driver and the
// way through it (sensor.driver = "iio").
TEST(LinuxI2cBusOpen, GivenKernelDriverOnTheAddress_ThenErrorNamesItAndTheIioDriver) {
  char tmpl[] = "/tmp/att-i2c-busy-XXXXXX";
  const std::string root = ::mkdtemp(tmpl);
  const std::string dev = root + "/i2c-7";
  const std::string sys = root + "/devices";
  ASSERT_EQ(::mkdir(sys.c_str(), 0700), 0);
  ASSERT_EQ(::mkdir((sys + "/7-0068").c_str(), 0700), 0);
  ASSERT_EQ(::symlink("../../../bus/i2c/drivers/inv-mpu6050-i2c", (sys + "/7-0068/driver").c_str()),
            0);
  const int fd = ::open(dev.c_str(), O_CREAT | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  struct stat st {};
  ASSERT_EQ(::fstat(fd, &st), 0);
  ::close(fd);
  g_fake = FakeAdapter{};
  g_fake.dev = st.st_dev;
  g_fake.ino = st.st_ino;
  g_fake.active = true;
  g_fake.slave_errno = EBUSY;
  LinuxI2cParams p;
  p.device = dev;
  p.address = 0x68;
  p.sysfs_i2c_devices = sys;
  std::string err;
  EXPECT_FALSE(LinuxI2cBus::open_when_present(p, &err));
  g_fake = FakeAdapter{};
  EXPECT_TRUE(contains(err, std::strerror(EBUSY))) << err;
  EXPECT_TRUE(contains(err, "inv-mpu6050-i2c")) << err;
  EXPECT_TRUE(contains(err, sys + "/7-0068/driver")) << err;
  EXPECT_TRUE(contains(err, "sensor.driver = \"iio\"")) << err;
  EXPECT_EQ(i2c_kernel_driver(p), "inv-mpu6050-i2c");
  p.address = 0x69;  // nothing bound there
  EXPECT_EQ(i2c_kernel_driver(p), "");
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace att::test
