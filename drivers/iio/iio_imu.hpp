// SPDX-License-Identifier: MIT
#pragma once
// An IMU through the kernel's Industrial I/O driver (inv_mpu6050, inv_icm42600, bmi160,
// st_lsm6dsx, ...): sensor.driver = "iio". The kernel owns the chip; we read what its
// driver exports under /sys/bus/iio/devices/iio:deviceN and /dev/iio:deviceN
// (Documentation/ABI/testing/sysfs-bus-iio).
//
// Direct sysfs and chardev access, not libiio: libiio 0.24's local backend opens, reads
// and closes an attribute file at every iio_channel_attr_read() (raw mode would cost
// three syscalls and a stdio buffer per channel per tick, where an open fd and one pread
// cost one), it reaches only the fixed /sys/bus/iio/devices and /dev (no test against a
// fake tree without the real kernel), and what we need of it (seven attributes, one
// chardev, the documented "[be|le]:[s|u]bits/storage>>shift" layout) is about 150 lines
// in sysfs.cpp and here.
//
// Raw mode (no trigger, e.g. inv_mpu6050 without an IRQ): each read() preads the seven
// in_*_raw files kept open (from offset 0, so no lseek), one sample per read, dated
// right after the reads on CLOCK_MONOTONIC.
// Buffer mode (a trigger or a hardware FIFO): init() enables the accel, anglvel, temp
// and timestamp scan elements (and disables any other), sets current_timestamp_clock to
// "monotonic" and buffer/enable; each read() drains /dev/iio:deviceN (non-blocking) and
// delivers every whole scan, dated by its timestamp channel. A gap in the timestamps
// over 1.5 sample periods counts the samples the kernel's buffer dropped (overruns,
// lost_samples, kFlagSamplesLost).
// Both: value = (raw + offset) * scale per channel (in_<type>_<axis>_scale, else the
// shared in_<type>_scale; offsets likewise, default 0) in m/s^2, rad/s and milli degC,
// turned into g, deg/s and degC, then multiplied by the type's mount matrix (identity
// when absent): the sample is in the frame the kernel's driver declares, and
// sensor.rotation takes it from there. No temperature channel: temp_c is NaN (no
// tempcal; flagged by the pipeline as uncompensated).
//
// Faults: a failing read (ENODEV once the device is unbound or its module removed)
// fault_after times in a row closes the device and raises kFlagSensorFault; read() then
// looks the device up again (by name, iio:deviceN or path) with back-off
// (drivers/recovery.hpp) and resumes once it is back. The look-up uses fixed buffers and
// no directory listing (iio:device0..63 by number), so it runs in the loop without
// allocating; only init() lists scan_elements/ to disable unknown channels.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/clock.hpp"
#include "drivers/recovery.hpp"
#include "drivers/sensor.hpp"
#include "sysfs.hpp"

namespace att::iio {

enum class Mode : std::uint8_t { automatic, buffer, raw };
std::string_view mode_name(Mode m);

// [sensor.iio] (entry.cpp).
struct IioConfig {
  // An IIO device name ("mpu6050", "icm42688"; the first iio:deviceN whose `name` matches),
  // "iio:deviceN", or an absolute sysfs path of the device directory.
  std::string device = "mpu6050";
  Mode mode = Mode::automatic;  // automatic: buffer when the device has a trigger or a FIFO
  double rate_hz = 0.0;         // written to sampling_frequency, Hz (0: left as it is)
  int fault_after = 5;          // consecutive failed reads before sensor_fault
  RecoveryBackoffParams recovery;
  // Where the look-up starts: the kernel's, or a test's fake tree.
  std::string devices_dir = "/sys/bus/iio/devices";
  std::string dev_dir = "/dev";  // where iio:deviceN's character device is
};

// Never reset by the driver.
struct IioCounters {
  std::uint64_t reads = 0;               // read() calls on a running device
  std::uint64_t samples = 0;             // samples delivered
  std::uint64_t read_errors = 0;         // reads that failed (a channel or the chardev)
  std::uint64_t consecutive_errors = 0;  // current run of failed reads
  std::uint64_t faults = 0;              // times sensor_fault was raised
  std::uint64_t reopens = 0;             // look-ups tried after a fault
  std::uint64_t recoveries = 0;          // look-ups that reached running
  std::uint64_t buffer_reads = 0;        // chardev reads that returned scans
  std::uint64_t overruns = 0;            // timestamp gaps: the kernel's buffer dropped scans
  std::uint64_t lost_samples = 0;        // scans those gaps held
  std::uint64_t partial_bytes = 0;       // bytes of a scan split across reads (kept)
};

inline constexpr CounterField<IioCounters> kIioCounterFields[] = {
    {"reads", &IioCounters::reads},
    {"samples", &IioCounters::samples},
    {"read_errors", &IioCounters::read_errors},
    {"consecutive_errors", &IioCounters::consecutive_errors},
    {"faults", &IioCounters::faults},
    {"reopens", &IioCounters::reopens},
    {"recoveries", &IioCounters::recoveries},
    {"buffer_reads", &IioCounters::buffer_reads},
    {"overruns", &IioCounters::overruns},
    {"lost_samples", &IioCounters::lost_samples},
    {"partial_bytes", &IioCounters::partial_bytes},
};

class IioImu final : public ImuDriver {
 public:
  enum class State : std::uint8_t { stopped, reopen_pending, running };
  // Channel slots: accel x, y, z, anglvel x, y, z, temp, timestamp.
  static constexpr std::size_t kChannels = 8;
  static constexpr std::size_t kTemp = 6;
  static constexpr std::size_t kTimestamp = 7;

  // clock must outlive the driver.
  IioImu(Clock& clock, IioConfig config);
  ~IioImu() override;
  IioImu(const IioImu&) = delete;
  IioImu& operator=(const IioImu&) = delete;

  bool init() override;
  bool retry_in_background() override;
  void read(SensorBatch* out) override;

  std::string_view state_name() const override;
  std::uint32_t flags() const override { return flags_; }
  void counters(SensorCounterTable* out) const override {
    counters_to_table(counters_, kIioCounterFields, out);
  }
  const IioCounters& counters() const { return counters_; }
  std::string_view last_error() const override { return last_error_; }
  std::string describe() const override;
  double sample_rate_hz() const override { return rate_hz_; }
  void info(SensorInfoTable* out) const override;

  State state() const { return state_; }
  Mode mode() const { return mode_; }  // the mode in use (buffer or raw once open)
  const char* device_dir() const { return dir_; }
  const std::array<double, 9>& accel_mount() const { return mount_[0]; }

 private:
  struct Channel {
    bool present = false;
    double scale = 0.0;   // units per count (m/s^2, rad/s, milli degC; ns for the timestamp)
    double offset = 0.0;  // counts
    int raw_fd = -1;      // raw mode: in_*_raw, open
    ScanType type;        // buffer mode
    long index = -1;      // scan index
    std::size_t at = 0;   // byte offset in a scan
  };

  bool open_device();  // look up, open, configure; false with last_error_ set
  bool find_dir();
  bool read_identity();
  bool open_channel(std::size_t slot);
  bool read_mount_matrices();
  bool setup_buffer();
  bool disable_unknown_scan_elements();
  void close_device();
  void read_raw(SensorBatch* out);
  void read_buffer(SensorBatch* out);
  void decode_scan(const std::uint8_t* scan, ImuSample* s) const;
  void to_sample(const std::array<double, 7>& counts, double t_s, ImuSample* s) const;
  void read_failed(int err, const char* what);
  void set_error(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  bool attr_path(char* out, const char* name) const;

  Clock& clock_;
  IioConfig config_;
  State state_ = State::stopped;
  Mode mode_ = Mode::raw;
  bool blocking_ = false;  // inside init(): a listing of scan_elements/ is allowed
  RecoveryBackoff recovery_{config_.recovery};

  char dir_[kPathMax] = {};      // the device's sysfs directory
  char chardev_[kPathMax] = {};  // its /dev node
  char name_[64] = {};           // its `name`
  char kernel_driver_[64] = {};  // the kernel driver bound to its parent (device/driver)
  char channels_[160] = {};      // for STATS: the channels read
  std::array<Channel, kChannels> ch_{};
  std::array<std::array<double, 9>, 2> mount_{};  // accel, anglvel: row-major
  double rate_hz_ = 0.0;                          // sampling_frequency read back, Hz (0: unknown)
  int buffer_fd_ = -1;
  std::size_t scan_bytes_ = 0;
  // Raw bytes of at most one batch of scans (8 slots of at most 8 bytes each), and the
  // bytes of a scan left over from the previous read.
  std::array<std::uint8_t, SensorBatch::kCapacity * kChannels * 8> buf_{};
  std::size_t carry_ = 0;
  bool have_last_ts_ = false;
  std::int64_t last_ts_ns_ = 0;

  std::uint32_t flags_ = 0;
  IioCounters counters_;
  char last_error_[512] = {};
};

}  // namespace att::iio
