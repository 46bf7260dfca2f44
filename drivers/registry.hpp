// SPDX-License-Identifier: MIT
#pragma once
// The sensor drivers by name, as gpsd's driver table: `sensor.driver` in attituded.toml
// picks one entry. Each entry reads its own keys of the config into its own settings
// struct and builds its driver from them; nothing outside the driver's folder names
// the chip. Adding a chip: a folder under drivers/ with the driver and its entry, and
// one line in kSensorDrivers (registry.cpp).
#include <any>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "attitude/mounting.hpp"
#include "attitude/vibration.hpp"
#include "data_ready.hpp"
#include "section_configs.hpp"
#include "sensor.hpp"

namespace att {

class TomlSection;

// Every driver's parsed settings, by driver name. A driver absent here runs with the
// defaults of its settings struct.
using SensorDriverConfigs = SectionConfigs;

// What a driver's factory gets besides its own settings.
struct SensorSetup {
  const SensorDriverConfigs* drivers = nullptr;  // every driver's settings
  std::string config_source;                     // config file path, for relative paths
  Mounting mounting;                             // chip -> body (sensor.rotation)
  GpioLine data_ready_pin;                       // sensor.drdy_gpio; empty: none
  bool mag_bypass = false;  // a magnetometer behind the chip's I2C bypass ([mag] path)
};

struct SensorDriverEntry {
  std::string_view name;     // the value of sensor.driver
  std::string_view summary;  // one line for docs and errors
  // Reads the driver's keys. `sensor` is the [sensor] table; a driver keeps its own
  // keys in [sensor.<name>] (sensor.sub(name)). Errors go to the section; the settings
  // returned hold the defaults for what is absent or wrong.
  std::any (*parse)(TomlSection& sensor);
  // Builds the driver (opens its bus); null with *error naming what failed.
  std::unique_ptr<ImuDriver> (*make)(const SensorSetup& setup, std::string* error);
  // The gyro full scale the settings select, deg/s: the bound of a plausible zero-rate
  // offset (a tempcal beyond it is refused).
  double (*gyro_full_scale_dps)(const SensorDriverConfigs& drivers);
  // The chip can pulse a data-ready pin at each sample (sensor.drdy_gpio is allowed).
  bool data_ready_pin = false;
  // The i2c-dev device the settings put the chip on ("/dev/i2c-1"): the default of a
  // magnetometer beside it (mag.device).
  std::string (*bus_device)(const SensorDriverConfigs& drivers) = nullptr;
  // The readings at which the configured ranges clip, chip frame (the pipeline's clip
  // counters); null: the driver does not say, nothing is counted.
  ClipLevels (*clip_levels)(const SensorDriverConfigs& drivers) = nullptr;
};

// Every driver, in the order they are documented.
std::span<const SensorDriverEntry> sensor_drivers();
// The entry for `name`, or null with *error = `sensor.driver: "x" is not one of ...`.
const SensorDriverEntry* find_sensor_driver(std::string_view name, std::string* error);
// The names, for the parser's allowed values.
std::vector<std::string> sensor_driver_names();
// find_sensor_driver() and its make().
std::unique_ptr<ImuDriver> make_sensor_driver(std::string_view name, const SensorSetup& setup,
                                              std::string* error);

}  // namespace att
