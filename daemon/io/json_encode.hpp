// SPDX-License-Identifier: MIT
#pragma once
// Every JSON the daemon sends (proto/socket-protocol.md): the protocol lines, the
// flag names and the STATS document. Moves data between structs and JSON, nothing else;
// the socket server only moves the bytes. One object per line, no '\n' inside.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "attitude/pipeline.hpp"
#include "counter_table.hpp"
#include "settings.hpp"
#include "snapshot.hpp"

namespace att::io {

// Project version, "0.1.0" (CMake PROJECT_VERSION): VERSION's "release".
std::string_view project_release();
inline constexpr int kSocketProtoVersion = 1;

// strerror(err): the text of a "last_error" in STATS and of log lines.
std::string errno_text(int err);

// Names of the set att::Flag bits, in bit order; bits without a name are left out.
nlohmann::json flag_names(std::uint32_t flags);

// {name: counter} for every field of the table.
template <class Counters>
nlohmann::json counters_json(const Counters& counters, CounterTable<Counters> table) {
  nlohmann::json j = nlohmann::json::object();
  for (const CounterField<Counters>& f : table) j[f.name] = counters.*f.member;
  return j;
}

// One section of STATS: {"class":"STATS", name: fn(), ...}, fn evaluated per request.
struct StatsSection {
  std::string name;
  std::function<nlohmann::json()> fn;
};
using StatsSections = std::vector<StatsSection>;

// STATS "filter": the PipelineStatus, rates body frame, deg/s.
nlohmann::json filter_status_json(const PipelineStatus& s);

// Lines of the protocol.
std::string version_line();
std::string attitude_line(const AttitudeSnapshot& s);  // roll/pitch/yaw from s.q_nb
std::string raw_line(const AttitudeSnapshot& s);
std::string error_line(std::string_view message);
std::string watch_line(double watch_rate_hz, double raw_rate_hz);  // 0 = off
// RELOAD; not_applied: changed keys that take effect only at a restart (always present).
std::string reload_ok_line(const std::vector<std::string>& not_applied = {});
// CONFIG: {"class":"CONFIG","file":..., "config":{section:{key:value}}}, nested by the
// dots of the keys, in their order.
std::string config_line(const std::string& file, const Settings& settings);
// The sections in their order, after "class"; an exception of a section propagates.
std::string stats_line(const StatsSections& sections);

}  // namespace att::io
