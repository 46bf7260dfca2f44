// SPDX-License-Identifier: MIT
#include "entry.hpp"

#include "toml_reader.hpp"

namespace att::iio {

IioConfig parse_config(TomlSection& sensor) {
  IioConfig c;
  TomlSection s = sensor.sub("iio");
  std::string device = c.device;
  if (s.get_string("device", &device)) {
    if (device.empty() || device.find('\0') != std::string::npos ||
        (device[0] != '/' && device.find('/') != std::string::npos))
      s.error(s.node("device"), "device",
              "must be an IIO device name (\"mpu6050\"), \"iio:deviceN\" or an absolute sysfs "
              "path");
    else
      c.device = device;
  }
  std::string mode(mode_name(c.mode));
  s.get_string("mode", &mode, {"auto", "buffer", "raw"});
  c.mode = mode == "buffer" ? Mode::buffer : mode == "raw" ? Mode::raw : Mode::automatic;
  s.get_double("rate_hz", 0.0, 100000.0, &c.rate_hz);
  get_int_as(s, "fault_after", 1, 10000, &c.fault_after);
  s.finish();
  return c;
}

std::unique_ptr<ImuDriver> make_driver(const SensorSetup& setup, std::string* error) {
  if (error) error->clear();
  return std::make_unique<IioStack>(setup.drivers->get<IioConfig>(kDriverEntry.name));
}

}  // namespace att::iio
