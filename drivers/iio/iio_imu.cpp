// SPDX-License-Identifier: MIT
#include "iio_imu.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "attitude/units.hpp"
#include "drivers/bus.hpp"

namespace att::iio {
namespace {

constexpr int kMaxDeviceNumber = 64;  // iio:device0..63 are looked at by name

// Per slot: the ABI's channel name (in_<name>_raw, scan_elements/in_<name>_en) and the
// type its shared attributes carry (in_<type>_scale).
struct SlotName {
  const char* channel;
  const char* type;
};
constexpr SlotName kSlots[IioImu::kChannels] = {
    {"accel_x", "accel"},     {"accel_y", "accel"},       {"accel_z", "accel"},
    {"anglvel_x", "anglvel"}, {"anglvel_y", "anglvel"},   {"anglvel_z", "anglvel"},
    {"temp", "temp"},         {"timestamp", "timestamp"},
};

bool exists(const char* path) { return ::access(path, F_OK) == 0; }

// Writes `value` (no newline) unless the attribute already holds it: under a read-only
// /sys (systemd's ProtectKernelTunables=) a device set up beforehand (a udev rule) is
// accepted as it is. 0, or the write's -errno.
int ensure_attr(const char* path, const char* value) {
  const int rc = write_attr(path, value);
  if (rc == 0) return 0;
  char now[64];
  return read_attr(path, now, sizeof now) > 0 && std::strcmp(now, value) == 0 ? 0 : rc;
}

const char* base_name(const char* path) {
  const char* slash = std::strrchr(path, '/');
  return slash ? slash + 1 : path;
}

}  // namespace

std::string_view mode_name(Mode m) {
  switch (m) {
    case Mode::automatic: return "auto";
    case Mode::buffer: return "buffer";
    case Mode::raw: return "raw";
  }
  return "?";
}

IioImu::IioImu(Clock& clock, IioConfig config) : clock_(clock), config_(std::move(config)) {}

IioImu::~IioImu() { close_device(); }

std::string_view IioImu::state_name() const {
  switch (state_) {
    case State::stopped: return "stopped";
    case State::reopen_pending: return "reopen_pending";
    case State::running: return "running";
  }
  return "?";
}

std::string IioImu::describe() const {
  if (dir_[0] == '\0') return "IIO device \"" + config_.device + "\"";
  return std::string("IIO ") + name_ + " at " + dir_ + " (" + std::string(mode_name(mode_)) +
         " mode)";
}

void IioImu::info(SensorInfoTable* out) const {
  out->add("device", dir_);
  out->add("name", name_);
  out->add("mode", mode_name(mode_));
  out->add("kernel_driver", kernel_driver_);
  out->add("channels", channels_);
}

void IioImu::set_error(const char* fmt, ...) {
  int n = std::snprintf(last_error_, sizeof last_error_,
                        "iio %s: ", dir_[0] ? dir_ : config_.device.c_str());
  std::size_t off = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof last_error_ - 1);
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(last_error_ + off, sizeof last_error_ - off, fmt, ap);
  va_end(ap);
}

bool IioImu::attr_path(char* out, const char* name) const {
  return join_path(out, kPathMax, dir_, name);
}

// The device directory: a path as given, iio:deviceN under devices_dir, or the first
// iio:deviceN there whose `name` is the configured one.
bool IioImu::find_dir() {
  const char* want = config_.device.c_str();
  dir_[0] = '\0';
  if (want[0] == '/') {
    std::snprintf(dir_, sizeof dir_, "%s", want);
    if (!exists(dir_)) {
      set_error("no such device directory");
      return false;
    }
    return true;
  }
  char path[kPathMax];
  if (std::strncmp(want, "iio:device", 10) == 0) {
    if (!join_path(dir_, sizeof dir_, config_.devices_dir.c_str(), want) || !exists(dir_)) {
      dir_[0] = '\0';
      set_error("%s/%s is not there (driver not bound?)", config_.devices_dir.c_str(), want);
      return false;
    }
    return true;
  }
  for (int n = 0; n < kMaxDeviceNumber; ++n) {
    std::snprintf(path, sizeof path, "%s/iio:device%d/name", config_.devices_dir.c_str(), n);
    char name[64];
    if (read_attr(path, name, sizeof name) > 0 && std::strcmp(name, want) == 0) {
      std::snprintf(dir_, sizeof dir_, "%s/iio:device%d", config_.devices_dir.c_str(), n);
      return true;
    }
  }
  set_error("no IIO device named \"%s\" under %s (kernel driver not loaded or not bound?)", want,
            config_.devices_dir.c_str());
  return false;
}

// `name`, the kernel driver of the parent device, and the chardev.
bool IioImu::read_identity() {
  char path[kPathMax];
  if (!attr_path(path, "name") || read_attr(path, name_, sizeof name_) <= 0) {
    set_error("%s: cannot read the device name", path);
    return false;
  }
  kernel_driver_[0] = '\0';
  char link[kPathMax];
  // The chip's device is the IIO device's parent directory (an I2C client, "0-0068"):
  // "<dir>/.." resolves through the /sys/bus/iio/devices symlink to it.
  for (const char* rel : {"../driver", "device/driver"}) {
    if (!attr_path(path, rel)) continue;
    const ssize_t n = ::readlink(path, link, sizeof link - 1);
    if (n > 0) {
      link[n] = '\0';
      std::snprintf(kernel_driver_, sizeof kernel_driver_, "%.63s", base_name(link));
      break;
    }
  }
  return join_path(chardev_, sizeof chardev_, config_.dev_dir.c_str(), base_name(dir_));
}

// Scale and offset of one channel: the channel's own attribute, else its type's.
bool IioImu::open_channel(std::size_t slot) {
  Channel& c = ch_[slot];
  c = Channel{};
  const SlotName& sn = kSlots[slot];
  char path[kPathMax];
  char text[64];
  char file[96];
  if (slot == kTimestamp) {
    c.present = true;
    c.scale = 1e-9;  // ns -> s
    return true;
  }
  std::snprintf(file, sizeof file, "in_%s_raw", sn.channel);
  attr_path(path, file);
  const bool has_raw = exists(path);
  if (mode_ == Mode::raw) {
    if (!has_raw) {
      if (slot == kTemp) return true;  // no temperature channel: temp_c NaN
      set_error("%s: missing (the device has no %s channel)", path, sn.channel);
      return false;
    }
    c.raw_fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (c.raw_fd < 0) {
      char eb[96];
      set_error("%s: %s", path, errno_text(errno, eb, sizeof eb));
      return false;
    }
  }
  c.present = true;
  bool have_scale = false;
  for (const char* prefix : {sn.channel, sn.type}) {
    std::snprintf(file, sizeof file, "in_%s_scale", prefix);
    attr_path(path, file);
    if (read_attr(path, text, sizeof text) > 0) {
      if (!parse_double(text, &c.scale) || c.scale == 0.0) {
        set_error("%s: \"%s\" is not a non-zero number", path, text);
        return false;
      }
      have_scale = true;
      break;
    }
  }
  if (!have_scale && slot == kTemp && mode_ == Mode::buffer) {
    c.present = false;  // a temperature scan element without a scale: no temperature
    return true;
  }
  if (!have_scale) {
    set_error("%s: missing (nor in_%s_scale): no scale for %s", path, sn.channel, sn.channel);
    return false;
  }
  for (const char* prefix : {sn.channel, sn.type}) {
    std::snprintf(file, sizeof file, "in_%s_offset", prefix);
    attr_path(path, file);
    if (read_attr(path, text, sizeof text) > 0) {
      if (!parse_double(text, &c.offset)) {
        set_error("%s: \"%s\" is not a number", path, text);
        return false;
      }
      break;
    }
  }
  return true;
}

bool IioImu::read_mount_matrices() {
  const char* types[2] = {"accel", "anglvel"};
  for (std::size_t i = 0; i < 2; ++i) {
    mount_[i] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    char file[64];
    char path[kPathMax];
    char text[160];
    std::snprintf(file, sizeof file, "in_%s_mount_matrix", types[i]);
    attr_path(path, file);
    long got = read_attr(path, text, sizeof text);
    if (got <= 0) {  // some drivers have one for the device
      attr_path(path, "mount_matrix");
      got = read_attr(path, text, sizeof text);
    }
    if (got > 0 && !parse_mount_matrix(text, &mount_[i])) {
      set_error("%s: \"%s\" is not a 3x3 matrix \"a, b, c; d, e, f; g, h, i\"", path, text);
      return false;
    }
  }
  return true;
}

// Only in init(): every scan element but ours off (a listing allocates).
bool IioImu::disable_unknown_scan_elements() {
  char dir[kPathMax];
  attr_path(dir, "scan_elements");
  DIR* d = ::opendir(dir);
  if (!d) return true;
  while (const dirent* e = ::readdir(d)) {
    const std::size_t len = std::strlen(e->d_name);
    if (len < 6 || std::strcmp(e->d_name + len - 3, "_en") != 0) continue;
    bool ours = false;
    for (const SlotName& sn : kSlots) {
      char want[96];
      std::snprintf(want, sizeof want, "in_%s_en", sn.channel);
      ours = ours || std::strcmp(e->d_name, want) == 0;
    }
    char path[kPathMax];
    if (!ours && join_path(path, sizeof path, dir, e->d_name)) write_attr(path, "0");
  }
  ::closedir(d);
  return true;
}

// Scan elements on, the layout from their _index and _type, timestamps on CLOCK_MONOTONIC,
// the buffer on, the chardev open.
bool IioImu::setup_buffer() {
  char path[kPathMax];
  char text[64];
  char file[96];
  attr_path(path, "buffer/enable");
  char enabled[8] = {};
  read_attr(path, enabled, sizeof enabled);
  // Off while the scan elements change; left on when it cannot be written (read-only
  // /sys) and the elements then must already be as below.
  if (std::strcmp(enabled, "1") == 0 && write_attr(path, "0") == 0) enabled[0] = '0';
  if (blocking_ && enabled[0] != '1') disable_unknown_scan_elements();
  attr_path(path, "current_timestamp_clock");
  if (ensure_attr(path, "monotonic") < 0 || read_attr(path, text, sizeof text) <= 0 ||
      std::strcmp(text, "monotonic") != 0) {
    set_error(
        "%s: cannot set \"monotonic\" (the samples' timestamps would not be "
        "CLOCK_MONOTONIC)",
        path);
    return false;
  }
  std::array<std::size_t, kChannels> order{};
  std::size_t n = 0;
  for (std::size_t slot = 0; slot < kChannels; ++slot) {
    Channel& c = ch_[slot];
    if (!c.present) continue;
    std::snprintf(file, sizeof file, "scan_elements/in_%s_en", kSlots[slot].channel);
    attr_path(path, file);
    if (!exists(path) && slot == kTemp) {  // a temperature without a scan element: none
      c.present = false;
      continue;
    }
    if (int rc = ensure_attr(path, "1"); rc < 0) {
      char eb[96];
      set_error("%s: %s (no %s scan element?)", path, errno_text(-rc, eb, sizeof eb),
                kSlots[slot].channel);
      return false;
    }
    std::snprintf(file, sizeof file, "scan_elements/in_%s_index", kSlots[slot].channel);
    attr_path(path, file);
    std::int64_t index = -1;
    if (read_attr(path, text, sizeof text) <= 0 || !parse_int(text, &index) || index < 0) {
      set_error("%s: missing or not an index", path);
      return false;
    }
    c.index = static_cast<long>(index);
    std::snprintf(file, sizeof file, "scan_elements/in_%s_type", kSlots[slot].channel);
    attr_path(path, file);
    if (read_attr(path, text, sizeof text) <= 0 || !parse_scan_type(text, &c.type)) {
      set_error("%s: \"%s\" is not a scan type \"[be|le]:[s|u]bits/storagebits>>shift\"", path,
                text);
      return false;
    }
    order[n++] = slot;
  }
  // In index order, each element aligned to its own size; the scan padded to the largest
  // (the kernel's iio_compute_scan_bytes()).
  for (std::size_t i = 1; i < n; ++i)  // insertion sort: at most eight
    for (std::size_t j = i; j > 0 && ch_[order[j]].index < ch_[order[j - 1]].index; --j)
      std::swap(order[j], order[j - 1]);
  std::size_t at = 0;
  std::size_t largest = 1;
  for (std::size_t i = 0; i < n; ++i) {
    Channel& c = ch_[order[i]];
    const std::size_t b = c.type.bytes();
    at = (at + b - 1) / b * b;
    c.at = at;
    at += b;
    largest = std::max(largest, b);
  }
  scan_bytes_ = (at + largest - 1) / largest * largest;
  attr_path(path, "buffer/enable");
  if (int rc = ensure_attr(path, "1"); rc < 0) {
    char eb[96];
    set_error("%s: %s (no trigger set? trigger/current_trigger)", path,
              errno_text(-rc, eb, sizeof eb));
    return false;
  }
  buffer_fd_ = ::open(chardev_, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (buffer_fd_ < 0) {
    char eb[96];
    set_error("%s: %s", chardev_, errno_text(errno, eb, sizeof eb));
    return false;
  }
  carry_ = 0;
  have_last_ts_ = false;
  return true;
}

bool IioImu::open_device() {
  close_device();
  if (!find_dir() || !read_identity()) return false;
  char path[kPathMax];
  char text[64];
  mode_ = config_.mode;
  if (mode_ == Mode::automatic) {
    // Buffered when the device can be: scan elements, and a trigger set (or none needed:
    // a device without trigger/ has its own FIFO).
    attr_path(path, "scan_elements/in_accel_x_en");
    const bool scan = exists(path);
    attr_path(path, "trigger/current_trigger");
    const bool needs_trigger = exists(path);
    const bool triggered = needs_trigger && read_attr(path, text, sizeof text) > 0;
    mode_ = scan && (!needs_trigger || triggered) ? Mode::buffer : Mode::raw;
  }
  for (std::size_t slot = 0; slot < kChannels; ++slot) {
    if (slot == kTimestamp && mode_ == Mode::raw) continue;
    if (!open_channel(slot)) return false;
  }
  if (!read_mount_matrices()) return false;
  attr_path(path, "sampling_frequency");
  if (config_.rate_hz > 0.0) {
    std::snprintf(text, sizeof text, "%g", config_.rate_hz);
    if (int rc = write_attr(path, text); rc < 0) {
      char eb[96];
      set_error("%s: writing %s: %s", path, text, errno_text(-rc, eb, sizeof eb));
      return false;
    }
  }
  rate_hz_ = 0.0;
  if (read_attr(path, text, sizeof text) > 0 && !parse_double(text, &rate_hz_)) rate_hz_ = 0.0;
  if (mode_ == Mode::buffer && !setup_buffer()) return false;
  std::size_t off = 0;
  for (std::size_t slot = 0; slot < kChannels; ++slot) {
    if (!ch_[slot].present) continue;
    const int w = std::snprintf(channels_ + off, sizeof channels_ - off, "%s%s", off ? "," : "",
                                kSlots[slot].channel);
    if (w > 0) off = std::min(off + static_cast<std::size_t>(w), sizeof channels_ - 1);
  }
  return true;
}

void IioImu::close_device() {
  for (Channel& c : ch_) {
    if (c.raw_fd >= 0) ::close(c.raw_fd);
    c.raw_fd = -1;
  }
  if (buffer_fd_ >= 0) {
    ::close(buffer_fd_);
    buffer_fd_ = -1;
    char path[kPathMax];
    if (attr_path(path, "buffer/enable")) write_attr(path, "0");  // gone already: ignored
  }
}

bool IioImu::init() {
  flags_ = 0;
  blocking_ = true;
  const bool ok = open_device();
  blocking_ = false;
  state_ = ok ? State::running : State::stopped;
  if (ok) {
    counters_.consecutive_errors = 0;
    recovery_.succeeded();
  } else {
    close_device();
  }
  return ok;
}

bool IioImu::retry_in_background() {
  if (state_ == State::running) return true;
  if ((flags_ & kFlagSensorFault) == 0) ++counters_.faults;
  flags_ |= kFlagSensorFault;
  state_ = State::reopen_pending;
  const double now = clock_.now_s();
  recovery_.start(now);
  recovery_.failed(now);  // the first attempt after recovery.initial_s
  return true;
}

void IioImu::read_failed(int err, const char* what) {
  ++counters_.read_errors;
  ++counters_.consecutive_errors;
  char eb[96];
  set_error("%s: %s", what, errno_text(err, eb, sizeof eb));
  if (counters_.consecutive_errors < static_cast<std::uint64_t>(config_.fault_after)) return;
  close_device();
  if ((flags_ & kFlagSensorFault) == 0) ++counters_.faults;
  flags_ |= kFlagSensorFault;
  state_ = State::reopen_pending;
  recovery_.start(clock_.now_s());
}

void IioImu::read(SensorBatch* out) {
  if (state_ == State::stopped) {
    out->clear(SensorStatus::stopped);
    out->flags = flags_;
    return;
  }
  if (state_ == State::reopen_pending) {
    out->clear(SensorStatus::reinitialising);
    const double now = clock_.now_s();
    if (recovery_.due(now)) {
      ++counters_.reopens;
      if (open_device()) {
        state_ = State::running;
        flags_ &= ~static_cast<std::uint32_t>(kFlagSensorFault);
        counters_.consecutive_errors = 0;
        ++counters_.recoveries;
        recovery_.succeeded();
      } else {
        close_device();
        recovery_.failed(now);
      }
    }
    out->flags = flags_;
    return;
  }
  ++counters_.reads;
  out->flags = 0;
  if (mode_ == Mode::buffer)
    read_buffer(out);
  else
    read_raw(out);
  out->flags = flags_ | (out->flags & kFlagSamplesLost);
}

void IioImu::to_sample(const std::array<double, 7>& counts, double t_s, ImuSample* s) const {
  auto value = [&](std::size_t slot) {
    return (counts[slot] + ch_[slot].offset) * ch_[slot].scale;
  };
  Vec3 a(value(0), value(1), value(2));
  Vec3 w(value(3), value(4), value(5));
  a /= kStandardGravity;
  w *= kDegPerRad;
  auto rotate = [](const std::array<double, 9>& m, const Vec3& v) {
    return Vec3(m[0] * v.x() + m[1] * v.y() + m[2] * v.z(),
                m[3] * v.x() + m[4] * v.y() + m[5] * v.z(),
                m[6] * v.x() + m[7] * v.y() + m[8] * v.z());
  };
  s->t_s = t_s;
  s->accel_g = rotate(mount_[0], a);
  s->gyro_dps = rotate(mount_[1], w);
  s->temp_c = ch_[kTemp].present ? value(kTemp) / 1000.0 : std::nan("");
}

void IioImu::read_raw(SensorBatch* out) {
  out->clear(SensorStatus::ok);
  std::array<double, 7> counts{};
  for (std::size_t slot = 0; slot < 7; ++slot) {
    if (!ch_[slot].present) continue;
    char text[32];
    const long got = pread_attr(ch_[slot].raw_fd, text, sizeof text);
    std::int64_t v = 0;
    if (got < 0 || !parse_int(text, &v)) {
      read_failed(got < 0 ? static_cast<int>(-got) : EPROTO, kSlots[slot].channel);
      out->clear(state_ == State::running ? SensorStatus::bus_error : SensorStatus::reinitialising);
      return;
    }
    counts[slot] = static_cast<double>(v);
  }
  counters_.consecutive_errors = 0;
  ImuSample s;
  to_sample(counts, clock_.now_s(), &s);
  out->push(s);
  ++counters_.samples;
}

void IioImu::decode_scan(const std::uint8_t* scan, ImuSample* s) const {
  std::array<double, 7> counts{};
  for (std::size_t slot = 0; slot < 7; ++slot)
    if (ch_[slot].present)
      counts[slot] = static_cast<double>(decode_element(ch_[slot].type, scan + ch_[slot].at));
  const Channel& ts = ch_[kTimestamp];
  const std::int64_t ns = decode_element(ts.type, scan + ts.at);
  to_sample(counts, static_cast<double>(ns) * 1e-9, s);
}

void IioImu::read_buffer(SensorBatch* out) {
  out->clear(SensorStatus::ok);
  // At most one batch of scans a read; the rest waits in the kernel for the next one.
  const std::size_t want = SensorBatch::kCapacity * scan_bytes_ - carry_;
  const ssize_t got = ::read(buffer_fd_, buf_.data() + carry_, want);
  if (got < 0) {
    if (errno == EAGAIN || errno == EINTR) {
      counters_.consecutive_errors = 0;
      return;
    }
    read_failed(errno, chardev_);
    out->clear(state_ == State::running ? SensorStatus::bus_error : SensorStatus::reinitialising);
    return;
  }
  counters_.consecutive_errors = 0;
  if (got == 0) return;
  ++counters_.buffer_reads;
  const std::size_t have = carry_ + static_cast<std::size_t>(got);
  const std::size_t scans = have / scan_bytes_;
  const Channel& ts = ch_[kTimestamp];
  const double period_ns = rate_hz_ > 0.0 ? 1e9 / rate_hz_ : 0.0;
  for (std::size_t k = 0; k < scans; ++k) {
    const std::uint8_t* scan = buf_.data() + k * scan_bytes_;
    const std::int64_t ns = decode_element(ts.type, scan + ts.at);
    if (have_last_ts_ && period_ns > 0.0) {
      const double gap = static_cast<double>(ns - last_ts_ns_) / period_ns;
      if (gap > 1.5) {
        const auto lost = static_cast<std::uint64_t>(std::llround(gap) - 1);
        ++counters_.overruns;
        counters_.lost_samples += lost;
        out->lost += lost;
        out->flags |= kFlagSamplesLost;
      }
    }
    have_last_ts_ = true;
    last_ts_ns_ = ns;
    ImuSample s;
    decode_scan(scan, &s);
    out->push(s);
  }
  counters_.samples += scans;
  carry_ = have - scans * scan_bytes_;
  if (carry_ > 0) {
    counters_.partial_bytes += carry_;
    std::memmove(buf_.data(), buf_.data() + scans * scan_bytes_, carry_);
  }
}

}  // namespace att::iio
