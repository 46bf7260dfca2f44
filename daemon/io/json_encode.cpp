// SPDX-License-Identifier: MIT
#include "json_encode.hpp"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "flag_names.hpp"

#ifndef ATT_RELEASE
#define ATT_RELEASE "unknown"
#endif

namespace att::io {
namespace {

// Protocol lines keep their keys in the order written (proto/socket-protocol.md).
using ojson = nlohmann::ordered_json;

// Invalid UTF-8 (a client's text echoed in an ERROR) is replaced, never thrown on.
std::string dump_line(const ojson& j) {
  return j.dump(-1, ' ', false, ojson::error_handler_t::replace);
}

ojson triple(const std::array<double, 3>& v) { return ojson::array({v[0], v[1], v[2]}); }

// Wall clock of a sample as ISO 8601 UTC with microseconds, "2026-12-16T13:28:36.123456Z";
// null when the loop took none.
ojson iso8601_utc(std::int64_t wall_ns) {
  if (wall_ns <= 0) return nullptr;
  const std::int64_t us = wall_ns / 1000;
  const auto secs = static_cast<time_t>(us / 1'000'000);
  tm utc{};
  if (gmtime_r(&secs, &utc) == nullptr) return nullptr;
  char buf[64];  // room for any int fields (GCC's -Wformat-truncation counts the worst case)
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(us % 1'000'000));
  return std::string(buf);
}

}  // namespace

std::string_view project_release() { return ATT_RELEASE; }

std::string errno_text(int err) { return std::string(std::strerror(err)); }

nlohmann::json flag_names(std::uint32_t flags) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& f : kFlagNames) {
    if ((flags & f.bit) != 0) names.push_back(std::string(f.name));
  }
  return names;
}

nlohmann::json filter_status_json(const PipelineStatus& s) {
  static constexpr const char* kIntegration[] = {"rectangle", "trapezoid", "interval"};
  auto arr = [](const std::array<double, 3>& v) {
    return nlohmann::json::array({v[0], v[1], v[2]});
  };
  return {{"mode", s.mode == FilterMode::paper ? "paper" : "complementary"},
          {"integration", kIntegration[static_cast<int>(s.integration)]},
          {"tau_s", s.tau_s},
          {"k", s.k},
          {"at_rest", s.at_rest},
          {"temp_c", std::isfinite(s.temp_c) ? nlohmann::json(s.temp_c) : nlohmann::json()},
          {"residual_bias_dps", arr(s.residual_bias_dps)},
          {"tempcal_dps", arr(s.tempcal_dps)},
          {"drift_dps", arr(s.drift_dps)},
          {"rest_rejected", s.rest_rejected}};
}

std::string version_line() {
  return dump_line(ojson{{"class", "VERSION"},
                         {"release", std::string(project_release())},
                         {"proto", kSocketProtoVersion}});
}

std::string attitude_line(const AttitudeSnapshot& s) {
  const EulerDeg e = euler_deg(s);
  return dump_line(
      ojson{{"class", "ATTITUDE"},
            {"t", s.t_s},
            {"time", iso8601_utc(s.wall_ns)},
            {"seq", s.seq},
            {"roll", e.roll_deg},
            {"pitch", e.pitch_deg},
            {"yaw", e.yaw_deg},
            {"q", ojson::array({s.q_nb[0], s.q_nb[1], s.q_nb[2], s.q_nb[3]})},
            {"std", triple(s.std_deg)},
            {"rate", triple(s.rate_dps)},
            {"accel", triple(s.accel_g)},
            {"lin_accel",
             ojson{{"body", triple(s.lin_accel_body_g)}, {"ned", triple(s.lin_accel_ned_g)}}},
            {"vib", ojson{{"accel", triple(s.vib_accel_g)}, {"gyro", triple(s.vib_gyro_dps)}}},
            {"temp", s.temp_c},
            {"dt", s.dt_s},
            {"flags", ojson(flag_names(s.flags))},
            {"age", s.age_s}});
}

std::string raw_line(const AttitudeSnapshot& s) {
  ojson j{{"class", "RAW"},
          {"t", s.t_s},
          {"time", iso8601_utc(s.wall_ns)},
          {"seq", s.seq},
          {"accel", triple(s.raw_accel_g)},
          {"gyro", triple(s.raw_gyro_dps)},
          {"temp", s.temp_c}};
  if (s.raw_mag) j["mag"] = triple(s.raw_mag_uT);  // a field read this loop period
  return dump_line(j);
}

std::string error_line(std::string_view message) {
  return dump_line(ojson{{"class", "ERROR"}, {"message", std::string(message)}});
}

std::string watch_line(double watch_rate_hz, double raw_rate_hz) {
  return dump_line(
      ojson{{"class", "WATCH"},
            {"attitude", {{"enable", watch_rate_hz > 0.0}, {"rate_hz", watch_rate_hz}}},
            {"raw", {{"enable", raw_rate_hz > 0.0}, {"rate_hz", raw_rate_hz}}}});
}

std::string reload_ok_line(const std::vector<std::string>& not_applied) {
  return dump_line(ojson{{"class", "RELOAD"}, {"ok", true}, {"not_applied", not_applied}});
}

std::string config_line(const std::string& file, const Settings& settings) {
  ojson config = ojson::object();
  for (const Setting& s : settings) {
    ojson* node = &config;
    std::string_view rest = s.key;
    for (std::size_t dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      ojson& child = (*node)[std::string(rest.substr(0, dot))];
      if (!child.is_object()) child = ojson::object();
      node = &child;
      rest.remove_prefix(dot + 1);
    }
    (*node)[std::string(rest)] = std::visit([](const auto& v) { return ojson(v); }, s.value);
  }
  return dump_line(ojson{{"class", "CONFIG"}, {"file", file}, {"config", std::move(config)}});
}

std::string stats_line(const StatsSections& sections) {
  ojson j{{"class", "STATS"}};
  for (const StatsSection& s : sections) j[s.name] = ojson(s.fn());
  return dump_line(j);
}

}  // namespace att::io
