#pragma once
// Tempcal TOML file, shared by `attitudectl fit/calibrate` and the daemon:
//   [gyro.x]
//   poly = [0.177127, -0.0029455]   # c0, c1, ... in deg/s, T in degC
//   t_min = 16.0
//   t_max = 71.0
#include <optional>
#include <string>

#include "attitude/tempcal.hpp"

namespace att {

std::optional<Tempcal> parse_tempcal(std::string_view toml_text, const std::string& source,
                                     std::string* error);
std::optional<Tempcal> load_tempcal(const std::string& path, std::string* error);
std::string format_tempcal(const Tempcal& cal, const std::string& comment);
// Write atomically: temporary file in the same directory, fsync, rename, fsync dir.
bool write_file_atomic(const std::string& path, const std::string& content, std::string* error);

}  // namespace att
