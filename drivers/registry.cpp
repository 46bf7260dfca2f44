// SPDX-License-Identifier: MIT
#include "registry.hpp"

#include "mpu6050/entry.hpp"
#include "sim/entry.hpp"

namespace att {
namespace {

// One line per driver.
constexpr SensorDriverEntry kSensorDrivers[] = {
    mpu6050::kDriverEntry,
    sim::kDriverEntry,
};

}  // namespace

std::span<const SensorDriverEntry> sensor_drivers() { return kSensorDrivers; }

std::vector<std::string> sensor_driver_names() {
  std::vector<std::string> names;
  for (const SensorDriverEntry& e : kSensorDrivers) names.emplace_back(e.name);
  return names;
}

const SensorDriverEntry* find_sensor_driver(std::string_view name, std::string* error) {
  for (const SensorDriverEntry& e : kSensorDrivers)
    if (e.name == name) return &e;
  std::string known;
  for (const SensorDriverEntry& e : kSensorDrivers)
    known += (known.empty() ? "\"" : ", \"") + std::string(e.name) + "\"";
  *error = "sensor.driver: \"" + std::string(name) + "\" is not one of " + known;
  return nullptr;
}

std::unique_ptr<ImuDriver> make_sensor_driver(std::string_view name, const SensorSetup& setup,
                                              std::string* error) {
  const SensorDriverEntry* e = find_sensor_driver(name, error);
  return e ? e->make(setup, error) : nullptr;
}

}  // namespace att
