// SPDX-License-Identifier: MIT
// attitudectl level: the installation's level trim. With the vehicle standing level and
// still, the daemon's body-frame accel (ATTITUDE, after the mounting and the trim it runs
// with) is averaged; taken back through that trim, it gives the tilt the mounted sensor
// shows, stored as [level] of the calibration file (attitude/mounting.hpp, LevelTrim).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

#include "attitude/mounting.hpp"
#include "client.hpp"
#include "commands.hpp"
#include "output_file.hpp"
#include "raw_stream.hpp"
#include "tempcal_file.hpp"

namespace att::ctl {
namespace {

struct Welford3 {
  std::size_t n = 0;
  Vec3 mean = Vec3::Zero(), m2 = Vec3::Zero();
  void add(const Vec3& x) {
    ++n;
    const Vec3 d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d.cwiseProduct(x - mean);
  }
  Vec3 stdev() const { return n > 1 ? Vec3(m2 / static_cast<double>(n - 1)).cwiseSqrt() : Vec3(); }
};

Vec3 vec3_of(const nlohmann::json& a) {
  return Vec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
}

// The trim the daemon runs with (STATS tempcal.level), zero when none, and its loop rate.
bool running_trim(Client& c, LevelTrim* out, double* rate_hz, std::string* error) {
  std::string line;
  if (!c.send({{"cmd", "stats"}}, error)) return false;
  for (;;) {
    auto j = c.next(5000, &line, error);
    if (!j) {
      if (error->empty()) *error = "no STATS answer";
      return false;
    }
    if (j->value("class", "") != "STATS") continue;
    *rate_hz = j->value("loop", nlohmann::json::object()).value("rate_hz", 50.0);
    const auto tc = j->value("tempcal", nlohmann::json::object());
    const auto lv = tc.value("level", nlohmann::json());
    *out = {};
    if (lv.is_object()) *out = {lv.value("roll_deg", 0.0), lv.value("pitch_deg", 0.0)};
    return true;
  }
}

}  // namespace

int run_level(const ClientOptions& c, const LevelOptions& o) {
  std::string err;
  if (!check_output_writable(o.output, &err)) {
    std::cerr << "attitudectl: " << err << "; nothing measured\n";
    return 1;
  }
  auto cal = load_tempcal_if_exists(o.output, &err);
  if (!cal) {
    std::cerr << "attitudectl: " << err << ": " << o.output << " would not be overwritten\n";
    return 1;
  }
  Client client;
  if (!client.connect(c.socket, &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return kExitNoDaemon;
  }
  LevelTrim before;
  double rate_hz = 50.0;
  if (!running_trim(client, &before, &rate_hz, &err)) {
    std::cerr << "attitudectl: level: " << err << "\n";
    return kExitNoDaemon;
  }
  std::cerr << "Keep the vehicle level and still for " << o.duration_s << " s.\n";
  if (!client.send({{"cmd", "watch"}, {"rate_hz", rate_hz}}, &err)) {  // every sample
    std::cerr << "attitudectl: level: " << err << "\n";
    return kExitNoDaemon;
  }
  Welford3 accel, rate;
  Vec3 attitude_sum = Vec3::Zero();  // roll, pitch as the daemon reports them, deg
  double t_first = NAN, t_last = NAN;
  std::string line;
  while (!(t_last - t_first >= o.duration_s)) {
    auto j = client.next(2000, &line, &err);
    if (!j) {
      std::cerr << "attitudectl: level: " << (err.empty() ? "no ATTITUDE within 2 s" : err) << "; "
                << o.output << " not written\n";
      return kExitNoDaemon;
    }
    if (j->value("class", "") != "ATTITUDE") continue;
    for (const auto& f : j->value("flags", nlohmann::json::array()))
      if (f == "stale" || f == "sensor_fault") {
        std::cerr << "attitudectl: level: the daemon reports " << f.get<std::string>()
                  << ": no valid attitude to level; " << o.output << " not written\n";
        return 1;
      }
    try {
      accel.add(vec3_of(j->at("accel")));
      rate.add(vec3_of(j->at("rate")));
      attitude_sum += Vec3(j->at("roll").get<double>(), j->at("pitch").get<double>(), 0.0);
      const double t = j->at("t").get<double>();
      if (std::isnan(t_first)) t_first = t;
      t_last = t;
    } catch (const nlohmann::json::exception& e) {
      std::cerr << "attitudectl: level: malformed ATTITUDE line (" << e.what() << "): " << line
                << "\n";
      return kExitDaemonError;
    }
  }
  const Vec3 rs = rate.stdev(), as = accel.stdev();
  if (rs.maxCoeff() > o.gyro_std_max_dps || as.maxCoeff() > o.accel_std_max_g) {
    std::fprintf(stderr,
                 "attitudectl: level: the vehicle moved (rate std up to %.3f deg/s, limit %g; "
                 "accel std up to %.4f g, limit %g); %s not written\n",
                 rs.maxCoeff(), o.gyro_std_max_dps, as.maxCoeff(), o.accel_std_max_g,
                 o.output.c_str());
    return 1;
  }
  // Back through the trim the daemon ran with: the mounted sensor's own tilt.
  const Vec3 f_mounted = before.matrix().transpose() * accel.mean;
  const LevelTrim trim = level_trim_from_accel(f_mounted);
  const Vec3 shown = attitude_sum / static_cast<double>(accel.n);
  std::printf(
      "level trim: roll %+.3f deg, pitch %+.3f deg (%zu samples over %.1f s; the daemon "
      "showed roll %+.3f, pitch %+.3f with the trim it had, roll %+.3f, pitch %+.3f)\n",
      trim.roll_deg, trim.pitch_deg, accel.n, t_last - t_first, shown.x(), shown.y(),
      before.roll_deg, before.pitch_deg);
  if (std::fabs(trim.roll_deg) > kLevelTrimMax_deg ||
      std::fabs(trim.pitch_deg) > kLevelTrimMax_deg) {
    std::fprintf(stderr,
                 "attitudectl: level: a tilt beyond +-%g deg is a mounting, not a trim: set "
                 "sensor.rotation in attituded.toml; %s not written\n",
                 kLevelTrimMax_deg, o.output.c_str());
    return 1;
  }
  cal->level = trim;
  char comment[200];
  std::snprintf(comment, sizeof comment,
                "attituded calibration file\n[level]: attitudectl level, %zu samples over %.1f s",
                accel.n, t_last - t_first);
  if (!write_file_atomic(o.output, format_tempcal(*cal, comment), &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  std::cerr << "wrote " << o.output << (cal->any() || cal->accel ? " (its other tables kept)" : "")
            << "\n";
  if (!o.reload) return 0;
  if (!client.send({{"cmd", "watch"}, {"enable", false}}, &err)) {
    std::cerr << "attitudectl: reload: " << err << "\n";
    return kExitNoDaemon;
  }
  return reload_daemon(client, o.output);
}

}  // namespace att::ctl
