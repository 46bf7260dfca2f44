// SPDX-License-Identifier: MIT
#pragma once
// Reading a whole config-side text file (attituded.toml, tempcal files) safely: only a
// regular file is read, and a FIFO without writer cannot block the caller (start-up,
// or a reload on the I/O thread). A directory or FIFO would otherwise read as an empty
// file, which parses as "all defaults" or "no compensation" without a word. A file past
// max_bytes is refused before a byte is read: a config or calibration is a few KiB, and
// a huge one (a sparse 2 GiB file) would take the memory and the parser's time.
#include <cstddef>
#include <string>

namespace att {

// The limit for attituded.toml and every calibration file (tempcal, accel, level, mag):
// 1 MiB, far above any real one.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;

// "1 MiB", "256 MiB": a limit for messages.
std::string size_limit_text(std::size_t bytes);

// False with *error = "PATH: cannot open: ...", "PATH: not a regular file",
// "PATH: N bytes, more than the 1 MiB limit" or "PATH: read error: ...".
bool read_regular_file(const std::string& path, std::string* text, std::string* error,
                       std::size_t max_bytes = kMaxConfigFileBytes);

}  // namespace att
