// SPDX-License-Identifier: MIT
// attituded.toml parser (daemon/config/config.hpp): the daemon's and attitudectl's config.
// Properties: never throws or crashes; a rejected file has at least one error and every
// error names the file; an accepted one holds values inside the documented ranges.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "can_sender.hpp"
#include "config.hpp"
#include "socket_server.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<att::ConfigError> errors;
  const auto cfg = att::parse_config(text, "fuzz.toml", &errors);
  if (!cfg) {
    if (errors.empty()) std::abort();
    for (const auto& e : errors)
      if (e.message.rfind("fuzz.toml", 0) != 0) std::abort();
    return 0;
  }
  if (!errors.empty()) std::abort();
  // Ranges from etc/attituded.toml.
  if (!(cfg->loop.rate_hz >= 1.0 && cfg->loop.rate_hz <= 1000.0)) std::abort();
  const auto& sock = cfg->outputs.params.get<att::io::SocketServerParams>("socket");
  if (sock.max_clients < 1 || sock.path.empty() || sock.path.size() > 107) std::abort();
  if (cfg->outputs.params.get<att::io::CanSenderParams>("can").base_id > 0x7FC) std::abort();
  if (!std::isfinite(cfg->filter.tau_s)) std::abort();
  return 0;
}
