// SPDX-License-Identifier: MIT
#pragma once
// The MPU-6050 in the driver registry: sensor.driver = "mpu6050", the chip on i2c-dev.
#include <memory>

#include "drivers/driver_stack.hpp"
#include "drivers/registry.hpp"
#include "mpu6050.hpp"

namespace att {
class TomlSection;
}

namespace att::mpu6050 {

// The driver with what it runs on: it owns its bus and its clocks (drivers/driver_stack.hpp).
class Mpu6050Stack final : public DriverStack<ImuDriver, Mpu6050> {
 public:
  // `bus_clock`: the bus's own clock when it needs one (the simulator), else null.
  Mpu6050Stack(std::unique_ptr<Clock> bus_clock, std::unique_ptr<Bus> bus, Mpu6050Config config)
      : DriverStack(std::move(bus_clock), std::move(bus), std::move(config)) {}

  void read(SensorBatch* out) override { chip().read(out); }
  void read_after_edge(SensorBatch* out, double edge_t_s) override {
    chip().read_after_edge(out, edge_t_s);
  }
  SampleClockReport sample_clock() const override { return chip().sample_clock(); }
  SelfTestReport self_test() const override { return chip().self_test(); }
};

// The chip's keys, in [sensor]: device, address, gyro_range_dps, accel_range_g, dlpf_hz,
// sample_rate_div, fifo, whoami, fault_after, stuck_after, self_test ("warn" unless set). The
// simulator, which is this chip on a simulated bus, uses them too.
Mpu6050Config parse_config(TomlSection& sensor);

// Within one LSB of the int16 full-scale codes at the configured ranges.
ClipLevels clip_levels(const SensorDriverConfigs& drivers);

std::unique_ptr<ImuDriver> make_driver(const SensorSetup& setup, std::string* error);

inline constexpr SensorDriverEntry kDriverEntry = {
    "mpu6050",
    "InvenSense MPU-6050 on Linux i2c-dev",
    [](TomlSection& sensor) { return std::any(parse_config(sensor)); },
    make_driver,
    [](const SensorDriverConfigs& d) {
      return static_cast<double>(d.get<Mpu6050Config>("mpu6050").gyro_range);
    },
    true,  // INT pin: INT_ENABLE DATA_RDY_EN
    [](const SensorDriverConfigs& d) { return d.get<Mpu6050Config>("mpu6050").bus.device; },
    clip_levels,
};

}  // namespace att::mpu6050
