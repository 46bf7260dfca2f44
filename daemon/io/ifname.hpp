// SPDX-License-Identifier: MIT
#pragma once
// A network interface name as the kernel takes it (net/core/dev.c, dev_valid_name()):
// 1 to IFNAMSIZ - 1 = 15 bytes, not "." or "..", no '/', ':', white space or NUL.
#include <cctype>
#include <string>

namespace att::io {

// "" when `name` is a valid interface name, else why not.
inline std::string interface_name_error(const std::string& name) {
  constexpr std::size_t kMaxBytes = 15;  // IFNAMSIZ 16 with the terminator
  if (name.empty() || name.size() > kMaxBytes)
    return "must be a network interface name of 1 to 15 bytes";
  if (name == "." || name == "..") return "'" + name + "' is no interface name";
  for (const char c : name) {
    if (c == '\0') return "an interface name has no NUL byte";
    if (c == '/' || c == ':' || std::isspace(static_cast<unsigned char>(c)))
      return "an interface name has no '/', ':' or white space";
  }
  return {};
}

}  // namespace att::io
