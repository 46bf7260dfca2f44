// SPDX-License-Identifier: MIT
#include "entry.hpp"

#include <algorithm>

#include "toml_reader.hpp"
#include "units.hpp"

namespace att::mpu6050 {

ClipLevels clip_levels(const SensorDriverConfigs& drivers) {
  const Mpu6050Config& c = drivers.get<Mpu6050Config>(kDriverEntry.name);
  return {int16_clip_level(1.0 / accel_lsb_per_g(c.accel_range)),
          int16_clip_level(1.0 / gyro_lsb_per_dps(c.gyro_range))};
}

Mpu6050Config parse_config(TomlSection& s) {
  Mpu6050Config c;
  std::string device = c.bus.device;
  if (s.get_string("device", &device)) {
    if (device.empty() || device[0] != '/' || device.find('\0') != std::string::npos)
      s.error(s.node("device"), "device", "must be an absolute path such as /dev/i2c-1");
    else
      c.bus.device = device;
  }
  get_int_as(s, "address", kI2cAddressLow, kI2cAddressHigh, &c.bus.address);
  long long g = static_cast<int>(c.gyro_range);
  if (s.get_int("gyro_range_dps", 250, 2000, &g)) {
    if (auto r = gyro_range_from_dps(static_cast<int>(g)))
      c.gyro_range = *r;
    else
      s.error(s.node("gyro_range_dps"), "gyro_range_dps", "must be 250, 500, 1000 or 2000");
  }
  long long a = static_cast<int>(c.accel_range);
  if (s.get_int("accel_range_g", 2, 16, &a)) {
    if (auto r = accel_range_from_g(static_cast<int>(a)))
      c.accel_range = *r;
    else
      s.error(s.node("accel_range_g"), "accel_range_g", "must be 2, 4, 8 or 16");
  }
  long long d = c.dlpf_hz;
  if (s.get_int("dlpf_hz", 5, 260, &d)) {
    if (dlpf_from_hz(static_cast<int>(d)))
      c.dlpf_hz = static_cast<int>(d);
    else
      s.error(s.node("dlpf_hz"), "dlpf_hz", "must be 260, 184, 94, 44, 21, 10 or 5");
  }
  get_int_as(s, "sample_rate_div", 0, 255, &c.sample_rate_div);
  s.get_bool("fifo", &c.fifo);
  std::vector<long long> w(c.whoami.begin(), c.whoami.end());  // the default, for the settings
  if (s.get_int_list("whoami", 0, 255, &w)) c.whoami.assign(w.begin(), w.end());
  get_int_as(s, "fault_after", 1, 10000, &c.fault_after);
  get_int_as(s, "stuck_after", 2, 1000000, &c.stuck_after);
  // A chip that fails its self-test is visible by default (flag, journal, STATS) and the
  // daemon runs on; "require" for a user who would rather not start on it.
  std::string self_test = c.self_test == SelfTestMode::off       ? "off"
                          : c.self_test == SelfTestMode::require ? "require"
                                                                 : "warn";
  s.get_string("self_test", &self_test, {"off", "warn", "require"});
  c.self_test = self_test == "off"       ? SelfTestMode::off
                : self_test == "require" ? SelfTestMode::require
                                         : SelfTestMode::warn;
  return c;
}

std::unique_ptr<ImuDriver> make_driver(const SensorSetup& setup, std::string* error) {
  Mpu6050Config c = setup.drivers->get<Mpu6050Config>(kDriverEntry.name);
  c.data_ready_int = !setup.data_ready_pin.empty();
  c.i2c_bypass = setup.mag_bypass;
  // An adapter not there yet is the chip's fault to retry (init fails, the daemon serves
  // sensor_fault and retries with back-off); a node that is no adapter, a busy address
  // or no permission is a setup error to fix.
  auto bus = LinuxI2cBus::open_when_present(c.bus, error);
  if (!bus) return nullptr;
  if (error) error->clear();
  c.device_name = bus->describe();
  return std::make_unique<Mpu6050Stack>(nullptr, std::move(bus), std::move(c));
}

}  // namespace att::mpu6050
