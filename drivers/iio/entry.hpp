// SPDX-License-Identifier: MIT
#pragma once
// The kernel's IIO drivers in the driver registry: sensor.driver = "iio", keys in
// [sensor.iio] (device, mode, rate_hz).
#include <memory>

#include "drivers/driver_stack.hpp"
#include "drivers/registry.hpp"
#include "iio_imu.hpp"

namespace att {
class TomlSection;
}

namespace att::iio {

// The driver with the clock it dates raw samples by.
class IioStack final : public ImuDriver {
 public:
  explicit IioStack(IioConfig config) : imu_(clock_, std::move(config)) {}
  bool init() override { return imu_.init(); }
  bool retry_in_background() override { return imu_.retry_in_background(); }
  void read(SensorBatch* out) override { imu_.read(out); }
  std::string_view state_name() const override { return imu_.state_name(); }
  std::uint32_t flags() const override { return imu_.flags(); }
  void counters(SensorCounterTable* out) const override { imu_.counters(out); }
  std::string_view last_error() const override { return imu_.last_error(); }
  std::string describe() const override { return imu_.describe(); }
  double sample_rate_hz() const override { return imu_.sample_rate_hz(); }
  void info(SensorInfoTable* out) const override { imu_.info(out); }

 private:
  MonotonicClock clock_;
  IioImu imu_;
};

IioConfig parse_config(TomlSection& sensor);
std::unique_ptr<ImuDriver> make_driver(const SensorSetup& setup, std::string* error);

// The bound of a plausible zero-rate offset, deg/s, before the device's scale is known:
// the largest full scale of the InvenSense, Bosch and ST gyros the kernel drives.
inline constexpr double kGyroFullScaleBound_dps = 2000.0;

inline constexpr SensorDriverEntry kDriverEntry = {
    "iio",
    "an IMU through the kernel's Industrial I/O driver (/sys/bus/iio, /dev/iio:deviceN)",
    [](TomlSection& sensor) { return std::any(parse_config(sensor)); },
    make_driver,
    [](const SensorDriverConfigs&) { return kGyroFullScaleBound_dps; },
    false,  // the kernel's driver owns the chip's interrupt
    nullptr,
};

}  // namespace att::iio
