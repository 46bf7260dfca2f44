// SPDX-License-Identifier: MIT
// attitudectl calibrate: the guided temperature calibration. The sensor stays still
// while its temperature changes; the RAW stream is binned by temperature with motion
// rejected, and at the span (or the time limit) each chip axis gets its polynomial.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "calib/calib.hpp"
#include "commands.hpp"
#include "output_file.hpp"
#include "raw_stream.hpp"

namespace att::ctl {
namespace {

std::string progress_text(const calib::Progress& p, double min_span_c, double elapsed_s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%6.0f s  T %6.2f °C  span %5.2f/%.1f °C  bins %zu (%zu..%zu samples)  %+6.2f "
                "°C/min  %s  motion segments %zu",
                elapsed_s, p.temp_c, p.span_c, min_span_c, p.bins, p.bin_min_samples,
                p.bin_max_samples, p.rate_c_per_min, p.motion ? "MOTION" : "still ",
                p.motion_segments);
  return buf;
}

// The daemon's tempcal file (STATS tempcal.file, resolved against its config) is
// `output`: the same file by st_dev/st_ino; a relative name (older daemons) by file name.
bool same_tempcal(const std::string& daemon_file, const std::string& output) {
  if (daemon_file.empty()) return false;
  if (daemon_file[0] != '/') {
    auto base = [](const std::string& p) { return p.substr(p.rfind('/') + 1); };
    return base(daemon_file) == base(output);
  }
  return !same_file_error({daemon_file}, {output}).empty();
}

}  // namespace

int reload_daemon(RawStream& raw, const std::string& output) {
  std::string err;
  if (!raw.client().send({{"cmd", "raw"}, {"enable", false}}, &err)) {
    std::cerr << "attitudectl: reload: " << err << "\n";
    return kExitNoDaemon;
  }
  return reload_daemon(raw.client(), output);
}

int reload_daemon(Client& c, const std::string& output) {
  std::string err, line;
  if (!c.send({{"cmd", "reload"}}, &err)) {
    std::cerr << "attitudectl: reload: " << err << "\n";
    return kExitNoDaemon;
  }
  for (;;) {
    auto j = c.next(10000, &line, &err);
    if (!j) {
      std::cerr << "attitudectl: reload: " << (err.empty() ? "interrupted" : err) << "\n";
      return kExitNoDaemon;
    }
    const std::string cls = j->value("class", "");
    if (cls == "ERROR") {
      std::cerr << "attitudectl: reload: daemon: " << j->value("message", std::string("error"))
                << "\n";
      return kExitDaemonError;
    }
    if (cls == "RELOAD") break;
  }
  // The daemon loads the file its config names; the run succeeded only when that is
  // this output and it loaded.
  if (!c.send({{"cmd", "stats"}}, &err)) {
    std::cerr << "attitudectl: reload: " << err << "\n";
    return kExitNoDaemon;
  }
  for (;;) {
    auto j = c.next(5000, &line, &err);
    if (!j) {
      std::cerr << "attitudectl: reload: no STATS answer to confirm the tempcal in use: "
                << (err.empty() ? "interrupted" : err) << "\n";
      return kExitNoDaemon;
    }
    if (j->value("class", "") == "STATS") {
      const auto tc = j->value("tempcal", nlohmann::json::object());
      const std::string file = tc.value("file", "");
      if (!same_tempcal(file, output)) {
        std::cerr << "attitudectl: warning: the daemon reloaded, but its tempcal file is \"" << file
                  << "\", not " << output << " (set [tempcal] file in attituded.toml): " << output
                  << " is not in use\n";
        return kExitDaemonError;
      }
      if (!tc.value("loaded", false)) {
        std::cerr << "attitudectl: warning: the daemon did not load " << output << ": "
                  << tc.value("error", "") << "\n";
        return kExitDaemonError;
      }
      break;
    }
  }
  std::cerr << "reloaded: the daemon compensates with " << output << "\n";
  return 0;
}

int run_calibrate(const ClientOptions& c, const CalibrateOptions& o) {
  // A run takes up to --max-duration: an output that cannot be written fails now.
  std::string werr;
  if (!check_output_writable(o.fit.output, &werr)) {
    std::cerr << "attitudectl: " << werr << "; nothing recorded\n";
    return 1;
  }
  RawStream raw;
  if (int rc = start_raw_stream(&raw, c.socket, o.rate_hz)) return rc;
  calib::CalibParams p;
  p.order = o.fit.order;
  p.bin_c = o.fit.bin_c;
  calib::Calibrator cal(p);
  std::cerr << "Keep the sensor still while it warms up or cools down: the run needs "
            << o.fit.min_span_c << " °C of temperature change (at most " << o.max_duration_s
            << " s). Motion is detected and left out. Ctrl-C stops and fits what was collected.\n";

  const bool tty = isatty(STDERR_FILENO) == 1;
  const double t0 = monotonic_s();
  double last_print = -1e9, last_check = -1e9;
  const char* why = "interrupted";
  ImuSample s;
  for (;;) {
    const RunStep step = guided_run_step(raw, t0, o.max_duration_s, tty, &s, &why);
    if (step == RunStep::failed) return kExitNoDaemon;
    if (step == RunStep::done) break;
    const double elapsed = monotonic_s() - t0;
    if (step == RunStep::sample) cal.add(s);
    if (elapsed - last_check >= 0.25) {
      last_check = elapsed;
      const auto pr = cal.progress();
      if (elapsed - last_print >= (tty ? 0.25 : 5.0)) {  // a line every 5 s in a log
        last_print = elapsed;
        std::cerr << (tty ? "\r" : "") << progress_text(pr, o.fit.min_span_c, elapsed)
                  << (tty ? "\033[K" : "\n") << std::flush;
      }
      if (pr.span_c >= o.fit.min_span_c && o.fit.min_span_c > 0) {
        why = "temperature span reached";
        break;
      }
    }
  }
  cal.finish();
  std::cerr << (tty ? "\n" : "") << "stopped: " << why << "; "
            << progress_text(cal.progress(), o.fit.min_span_c, monotonic_s() - t0) << "\n";
  if (raw.gaps().gaps)
    std::cerr << "attitudectl: warning: " << raw.gaps().gaps << " seq gap(s) in the RAW stream (~"
              << raw.gaps().missing << " samples missed)\n";
  std::cerr << calib::motion_report(cal);
  const int rc =
      write_tempcal_fit(cal, o.fit, false, "attituded RAW stream (" + c.socket + ")", nullptr);
  if (rc != 0 || !o.reload) return rc;
  return reload_daemon(raw, o.fit.output);
}

}  // namespace att::ctl
