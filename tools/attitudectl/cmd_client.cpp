// attitudectl get | watch | raw | stats | reload: the daemon's socket, for people
// (one updating line, or a table) and for scripts (--json: the protocol lines).
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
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

void print_table(const nlohmann::json& j, const std::string& prefix) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      print_table(*it, key);
    } else if (it->is_array() && !it->empty() && (*it)[0].is_object()) {
      for (std::size_t i = 0; i < it->size(); ++i)
        print_table((*it)[i], key + "[" + std::to_string(i) + "]");
    } else if (key != "class") {
      std::printf("%-34s %s\n", key.c_str(),
                  it->is_string() ? it->get<std::string>().c_str() : it->dump().c_str());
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
      print_table(*j, "");
    } else if (cls == "RELOAD") {
      std::cout << "reloaded\n";
    }
    return 0;
  }
}

}  // namespace

int run_get(const ClientOptions& o) { return request(o, {{"cmd", "get"}}, "ATTITUDE"); }
int run_stats(const ClientOptions& o) { return request(o, {{"cmd", "stats"}}, "STATS"); }
int run_reload(const ClientOptions& o) { return request(o, {{"cmd", "reload"}}, "RELOAD"); }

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
