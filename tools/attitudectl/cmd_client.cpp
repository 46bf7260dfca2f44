// SPDX-License-Identifier: MIT
// attitudectl get | watch | raw | stats | reload | config: the daemon's socket, for people
// (one updating line, or a table) and for scripts (--json: the protocol lines).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "client.hpp"
#include "commands.hpp"

namespace att::ctl {
namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::string flags_text(const nlohmann::json& j) {
  std::string s;
  if (j.contains("flags"))
    for (const auto& f : j["flags"]) {
      if (!s.empty()) s += ',';
      s += f.get<std::string>();
    }
  return s.empty() ? "-" : s;
}

std::string attitude_text(const nlohmann::json& j) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "roll %7.2f°  pitch %7.2f°  yaw %7.2f°  %5.1f °C  seq %llu  [%s]",
                j.value("roll", NAN), j.value("pitch", NAN), j.value("yaw", NAN),
                j.value("temp", NAN), j.value("seq", 0ull), flags_text(j).c_str());
  return buf;
}

// Element i of a numeric array member, NaN when the daemon's line lacks it.
double elem(const nlohmann::json& j, const char* key, std::size_t i) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() <= i || !(*it)[i].is_number()) return NAN;
  return (*it)[i].get<double>();
}

std::string raw_text(const nlohmann::json& j) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "t %.3f  accel %7.4f %7.4f %7.4f g  gyro %8.3f %8.3f %8.3f °/s  %6.2f °C",
                j.value("t", NAN), elem(j, "accel", 0), elem(j, "accel", 1), elem(j, "accel", 2),
                elem(j, "gyro", 0), elem(j, "gyro", 1), elem(j, "gyro", 2), j.value("temp", NAN));
  return buf;
}

// STATS for people: one block per section, one line per counter or per group of
// figures, each number rounded to what it means and given its unit (from the key's
// suffix: latency_us, dt_s, rate_hz, ...).
struct Unit {
  const char* suffix;
  const char* unit;  // "time" for seconds, scaled to s/ms/µs
  double to_base;    // factor to the base unit (s for times)
};
constexpr Unit kUnits[] = {{"_us", "time", 1e-6}, {"_s", "time", 1.0},  {"_hz", "Hz", 1.0},
                           {"_c", "°C", 1.0},     {"_dps", "°/s", 1.0}, {"_bytes", "B", 1.0},
                           {"_g", "g", 1.0},      {"_ppm", "ppm", 1.0}};

const Unit* unit_of(const std::string& key) {
  for (const auto& u : kUnits) {
    const std::size_t n = std::strlen(u.suffix);
    if (key.size() > n && key.compare(key.size() - n, n, u.suffix) == 0) return &u;
  }
  return nullptr;
}

// Three significant digits, no exponent below 1e6 ("123", "12.3", "0.0123").
std::string round3(double x) {
  char buf[64];
  if (!std::isfinite(x))
    std::snprintf(buf, sizeof buf, "%g", x);
  else if (std::fabs(x) >= 100.0 && std::fabs(x) < 1e6)
    std::snprintf(buf, sizeof buf, "%.0f", x);
  else
    std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

std::string inline_fields(const nlohmann::json& j, const Unit* unit);

// An array or object inside a line, its numbers to three significant digits as well:
// "[0.0123, -1.5]", "{name gyro_x  change 0.0211}".
std::string compact(const nlohmann::json& v, const Unit* u) {
  if (v.is_object()) return "{" + inline_fields(v, u) + "}";
  if (!v.is_array()) return v.is_number_float() ? round3(v.get<double>()) : v.dump();
  std::string list;
  for (const auto& e : v) list += (list.empty() ? "" : ", ") + compact(e, u);
  return "[" + list + "]";
}

std::string quantity(const nlohmann::json& v, const Unit* u, const std::string& key) {
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_structured()) {
    const bool with_unit = u && std::strcmp(u->unit, "time") != 0 && !v.empty();
    return compact(v, nullptr) + (with_unit ? std::string(" ") + u->unit : "");
  }
  if (v.is_string()) return v.get<std::string>().empty() ? "-" : v.get<std::string>();
  if (v.is_number_integer() && !u) return v.dump();
  if (!v.is_number()) return v.dump();
  double x = v.get<double>();
  if (!u) return round3(x);
  if (std::strcmp(u->unit, "time") != 0) return round3(x) + " " + u->unit;
  x *= u->to_base;
  if (key == "t_s") {  // a CLOCK_MONOTONIC time: to the ms, to set beside the journal
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f s", x);
    return buf;
  }
  const double a = std::fabs(x);
  if (a == 0.0 || a >= 1.0) return round3(x) + " s";
  if (a >= 1e-3) return round3(x * 1e3) + " ms";
  return round3(x * 1e6) + " µs";
}

std::string bare_name(const std::string& key) {
  const Unit* u = unit_of(key);
  return u ? key.substr(0, key.size() - std::strlen(u->suffix)) : key;
}

bool all_scalars(const nlohmann::json& j) {
  return std::all_of(j.begin(), j.end(), [](const nlohmann::json& v) { return v.is_primitive(); });
}

// "k v unit  k v unit" for an object of scalars; `unit` applies to its numbers when the
// object's own key carries it (latency_us: {p50: 123}).
std::string inline_fields(const nlohmann::json& j, const Unit* unit) {
  std::string line;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const Unit* u = unit_of(it.key());
    if (!u && it->is_number_float()) u = unit;  // an integer inside (dt_s.n) is a count
    if (!line.empty()) line += "  ";
    line += bare_name(it.key()) + " " + quantity(*it, u, it.key());
  }
  return line;
}

constexpr std::size_t kOverrunsShown = 8;

void print_stats(const nlohmann::json& j) {
  for (auto sec = j.begin(); sec != j.end(); ++sec) {
    if (sec.key() == "class") continue;
    if (!sec->is_object()) {
      std::printf("%-28s %s\n", sec.key().c_str(), quantity(*sec, unit_of(sec.key()), "").c_str());
      continue;
    }
    std::printf("%s\n", sec.key().c_str());
    for (auto it = sec->begin(); it != sec->end(); ++it) {
      const std::string name = bare_name(it.key());
      if (it->is_object()) {
        std::printf("  %-26s %s\n", name.c_str(), inline_fields(*it, unit_of(it.key())).c_str());
      } else if (it->is_array() && !all_scalars(*it)) {
        if (it->empty()) std::printf("  %-26s -\n", name.c_str());
        // The overrun log: its newest events (--json has all of them).
        const std::size_t from = it.key() == "recent_overruns" && it->size() > kOverrunsShown
                                     ? it->size() - kOverrunsShown
                                     : 0;
        if (from > 0) std::printf("  %-26s %zu earlier (--json)\n", name.c_str(), from);
        for (std::size_t i = from; i < it->size(); ++i)
          std::printf("  %-26s %s\n", (name + "[" + std::to_string(i) + "]").c_str(),
                      (*it)[i].is_object() ? inline_fields((*it)[i], nullptr).c_str()
                                           : compact((*it)[i], nullptr).c_str());
      } else if (it->is_array()) {
        // A vector (x, y, z of residual_bias_dps): its numbers, then its unit once.
        const Unit* u = unit_of(it.key());
        std::string list;
        for (const auto& v : *it) {
          if (!list.empty()) list += u ? " " : ",";
          list += quantity(v, nullptr, "");
        }
        if (!list.empty() && u && std::strcmp(u->unit, "time") != 0)
          list += std::string(" ") + u->unit;
        std::printf("  %-26s %s\n", name.c_str(), list.empty() ? "-" : list.c_str());
      } else {
        std::printf("  %-26s %s\n", name.c_str(),
                    quantity(*it, unit_of(it.key()), it.key()).c_str());
      }
    }
  }
}

int connect_or_fail(Client& c, const ClientOptions& o) {
  std::string err;
  if (!c.connect(o.socket, &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return kExitNoDaemon;
  }
  return 0;
}

// One request, one answer of the expected class.
int request(const ClientOptions& o, const nlohmann::json& cmd, const char* want) {
  Client c;
  if (int rc = connect_or_fail(c, o)) return rc;
  std::string err, line;
  if (!c.send(cmd, &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return kExitNoDaemon;
  }
  for (;;) {
    auto j = c.next(5000, &line, &err);
    if (!j) {
      std::cerr << "attitudectl: " << err << "\n";
      return kExitNoDaemon;
    }
    const std::string cls = j->value("class", "");
    if (cls == "ERROR") {
      if (o.json) std::cout << line << "\n";
      std::cerr << "attitudectl: daemon: " << j->value("message", "error") << "\n";
      return kExitDaemonError;
    }
    if (cls != want) continue;  // e.g. a stream still running from elsewhere
    if (o.json) {
      std::cout << line << "\n";
    } else if (cls == "ATTITUDE") {
      std::cout << attitude_text(*j) << "\n";
    } else if (cls == "STATS") {
      print_stats(*j);
    } else if (cls == "RELOAD") {
      const auto skipped = j->value("not_applied", nlohmann::json::array());
      std::cout << "reloaded\n";
      if (!skipped.empty()) {
        std::cout << "not applied until attituded restarts:";
        for (const auto& k : skipped) std::cout << " " << k.get<std::string>();
        std::cout << "\n";
      }
    } else if (cls == "CONFIG") {
      // In the daemon's order, the order of the file's sections and keys (nlohmann::json
      // would sort them).
      const auto ordered = nlohmann::ordered_json::parse(line);
      std::cout << j->value("file", std::string()) << "\n" << ordered["config"].dump(2) << "\n";
    }
    return 0;
  }
}

}  // namespace

int run_get(const ClientOptions& o) { return request(o, {{"cmd", "get"}}, "ATTITUDE"); }
int run_stats(const ClientOptions& o) { return request(o, {{"cmd", "stats"}}, "STATS"); }
int run_reload(const ClientOptions& o) { return request(o, {{"cmd", "reload"}}, "RELOAD"); }
int run_config(const ClientOptions& o) { return request(o, {{"cmd", "config"}}, "CONFIG"); }

int run_stream(const ClientOptions& o, const StreamOptions& s, bool raw) {
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  Client c;
  if (int rc = connect_or_fail(c, o)) return rc;
  std::string err, line;
  if (!c.send({{"cmd", raw ? "raw" : "watch"}, {"rate_hz", s.rate_hz}}, &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return kExitNoDaemon;
  }
  const bool tty = isatty(STDOUT_FILENO) == 1 && !o.json && !raw;
  const char* want = raw ? "RAW" : "ATTITUDE";
  std::uint64_t n = 0;
  const double t_end = s.duration_s > 0 ? s.duration_s : INFINITY;
  timespec t0{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  while (!g_stop) {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    const double elapsed = static_cast<double>(t.tv_sec - t0.tv_sec) +
                           1e-9 * static_cast<double>(t.tv_nsec - t0.tv_nsec);
    if (elapsed >= t_end || (s.count > 0 && n >= s.count)) break;
    auto j = c.next(200, &line, &err);
    if (!j) {
      if (g_stop || err.rfind("timed out", 0) == 0) continue;
      std::cerr << (tty ? "\n" : "") << "attitudectl: " << err << "\n";
      return kExitNoDaemon;
    }
    const std::string cls = j->value("class", "");
    if (cls == "ERROR") {
      std::cerr << "attitudectl: daemon: " << j->value("message", "error") << "\n";
      return kExitDaemonError;
    }
    if (cls != want) continue;
    ++n;
    if (o.json)
      std::cout << line << "\n" << std::flush;
    else if (tty)
      std::cout << "\r" << attitude_text(*j) << "\033[K" << std::flush;
    else
      std::cout << (raw ? raw_text(*j) : attitude_text(*j)) << "\n" << std::flush;
  }
  if (tty) std::cout << "\n";
  return 0;
}

}  // namespace att::ctl
