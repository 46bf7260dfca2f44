// SPDX-License-Identifier: MIT
#pragma once
// The configuration as the daemon runs with it: every key with its value (the file's,
// or the default when the file leaves it out), in parse order. The strict TOML reader
// (toml_reader.hpp) records it; "config" prints it and a reload compares it.
#include <string>
#include <variant>
#include <vector>

namespace att {

using SettingValue =
    std::variant<bool, long long, double, std::string, std::vector<long long>, std::vector<double>>;
struct Setting {
  std::string key;  // dotted path, "loop.rate_hz"
  SettingValue value;
};
using Settings = std::vector<Setting>;

}  // namespace att
