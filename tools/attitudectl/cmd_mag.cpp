// SPDX-License-Identifier: MIT
// attitudectl mag-fit / mag-calibrate: the magnetometer's hard and soft iron from field
// samples taken while the board turned through all orientations, offline from a
// recording with the mx_uT,my_uT,mz_uT columns or guided against the daemon's RAW
// stream, written into the [mag] section of the calibration file.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <vector>

#include "calib/mag_fit.hpp"
#include "commands.hpp"
#include "csv.hpp"
#include "output_file.hpp"
#include "raw_stream.hpp"
#include "tempcal_file.hpp"

namespace att::ctl {
namespace {

std::string mag_comment(const calib::MagFitResult& fit, const char* command,
                        const std::string& source) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "attituded calibration file\n[mag]: attitudectl %s, %s, %s\nfrom %s: %zu "
                "field samples, coverage %.0f %%; residual rms %.3f uT of %.3f uT",
                command, calib::mag_model_name(fit.model), utc_timestamp().c_str(), source.c_str(),
                fit.samples, fit.coverage * 100.0, fit.cal.residual_uT.value_or(0.0),
                fit.cal.field_uT.value_or(0.0));
  return buf;
}

// The fit, its report on stdout, and the [mag] section written atomically beside the
// sections the output already holds. Returns an exit code.
int write_mag_fit(const std::vector<Vec3>& field_uT, const calib::MagFitParams& params,
                  const std::string& output, const char* command, const std::string& source) {
  std::string err;
  const auto fit = calib::fit_mag(field_uT, params, &err);
  if (!fit) {
    std::cerr << "attitudectl: " << source << ": cannot fit: " << err << "; " << output
              << " not written\n";
    return 1;
  }
  // With --output - the file goes to standard output, the report to standard error.
  (is_stdout(output) ? std::cerr : std::cout) << calib::mag_fit_report(*fit) << std::flush;
  auto cal = load_output_tempcal(output, &err);
  if (!cal) {
    std::cerr << "attitudectl: " << err << ": " << output << " not overwritten\n";
    return 1;
  }
  const bool others = cal->any() || cal->accel || cal->level;
  cal->mag = fit->cal;
  if (!write_output(output, format_tempcal(*cal, mag_comment(*fit, command, source)), &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  std::cerr << "wrote " << (is_stdout(output) ? "standard output" : output)
            << (others ? " (its other sections kept)" : "") << "\n";
  return 0;
}

// One progress line: the coverage about the running sphere fit and the spread of the
// field's norm about its radius (a magnet or steel moving near widens it).
std::string mag_progress_line(double elapsed_s, std::size_t fields,
                              const std::optional<calib::MagSphere>& sphere, double target) {
  char buf[200];
  if (!sphere)
    std::snprintf(buf, sizeof buf, "%5.0f s  %6zu fields  coverage  0 %% of %.0f %%", elapsed_s,
                  fields, target * 100.0);
  else
    std::snprintf(buf, sizeof buf,
                  "%5.0f s  %6zu fields  coverage %3.0f %% of %.0f %%  |m - b| %.1f uT, spread "
                  "%.2f uT rms",
                  elapsed_s, fields, sphere->coverage * 100.0, target * 100.0, sphere->radius_uT,
                  sphere->rms_uT);
  return buf;
}

}  // namespace

int run_mag_fit(const MagFitOptions& o) {
  std::string name;
  int rc = 0;
  std::FILE* in = open_input(o.input, {o.output}, &name, &rc);
  if (!in) return rc;
  RawCsvReader reader(in, name);
  std::vector<Vec3> field_uT;
  ImuSample s;
  std::optional<MagSample> m;
  std::size_t rows = 0;
  while (reader.next(&s, &m)) {
    ++rows;
    if (m) field_uT.push_back(m->field_uT);
  }
  close_input(in);
  if (!reader.error().empty()) {
    std::cerr << "attitudectl: " << reader.error() << "; " << o.output << " not written\n";
    return 1;
  }
  if (!reader.mag_columns()) {
    std::cerr << "attitudectl: " << name
              << ":1: no mx_uT,my_uT,mz_uT columns (a recording without the magnetometer); "
              << o.output << " not written\n";
    return 1;
  }
  std::cerr << rows << " rows, " << field_uT.size() << " with a field sample\n";
  return write_mag_fit(field_uT, o.params, o.output, "mag-fit", name);
}

int run_mag_calibrate(const ClientOptions& c, const MagCalibrateOptions& o) {
  std::string err;
  if (is_stdout(o.output) && !check_output_writable(o.output, &err)) {  // before connecting
    std::cerr << "attitudectl: " << err << "\n";
    return kExitUsage;
  }
  RawStream raw;
  if (int rc = start_raw_stream(&raw, c.socket, 0.0)) return rc;  // every field
  const std::string output = o.output.empty() ? raw.tempcal_file() : o.output;
  if (!raw.has_mag()) {
    std::cerr << "attitudectl: mag-calibrate: the daemon runs no magnetometer ([mag] driver = "
                 "\"none\" in its attituded.toml): nothing to calibrate; "
              << (output.empty() ? std::string("nothing") : output) << " not written\n";
    return 1;
  }
  if (output.empty()) {
    std::cerr << "attitudectl: mag-calibrate: the daemon has no [tempcal] file configured: "
                 "give --output\n";
    return kExitUsage;
  }
  if (!check_output_writable(output, &err)) {
    std::cerr << "attitudectl: " << err << "; nothing recorded\n";
    return 1;
  }
  if (!load_tempcal_if_exists(output, &err)) {
    std::cerr << "attitudectl: " << err << ": " << output << " would not be overwritten\n";
    return 1;
  }
  std::cerr << "Turn the vehicle slowly through all orientations (upside down too, about every "
               "axis), away from steel and magnets, until the coverage reaches "
            << o.min_coverage * 100.0 << " %. Ctrl-C stops and fits what was collected.\n";
  const bool tty = isatty(STDERR_FILENO) == 1;
  const double t0 = monotonic_s();
  double last_check = -1e9, last_print = -1e9;
  const char* why = "interrupted";
  std::vector<Vec3> field_uT;
  ImuSample s;
  std::optional<MagSample> m;
  for (;;) {
    const RunStep step = guided_run_step(raw, t0, o.max_duration_s, tty, &s, &why, &m);
    if (step == RunStep::failed) return kExitNoDaemon;
    if (step == RunStep::done) break;
    if (m) field_uT.push_back(m->field_uT);
    // The sphere fit every 0.25 s (about 1 ms for 10^4 fields); a line every 0.25 s on a
    // terminal, every 2 s in a log.
    const double elapsed = monotonic_s() - t0;
    if (elapsed - last_check < 0.25) continue;
    last_check = elapsed;
    const auto sphere = calib::fit_mag_sphere(field_uT);
    if (sphere && sphere->coverage >= o.min_coverage && field_uT.size() >= o.params.min_samples) {
      why = "coverage reached";
      std::cerr << (tty ? "\r" : "")
                << mag_progress_line(elapsed, field_uT.size(), sphere, o.min_coverage)
                << (tty ? "\033[K" : "") << "\n";
      break;
    }
    if (elapsed - last_print >= (tty ? 0.25 : 2.0)) {
      last_print = elapsed;
      std::cerr << (tty ? "\r" : "")
                << mag_progress_line(elapsed, field_uT.size(), sphere, o.min_coverage)
                << (tty ? "\033[K" : "\n") << std::flush;
    }
  }
  std::cerr << (tty ? "\n" : "") << "stopped: " << why << "; " << field_uT.size()
            << " field samples\n";
  if (raw.gaps().gaps)
    std::cerr << "attitudectl: warning: " << raw.gaps().gaps << " seq gap(s) in the RAW stream (~"
              << raw.gaps().missing << " samples missed)\n";
  const int rc = write_mag_fit(field_uT, o.params, output, "mag-calibrate",
                               "attituded RAW stream (" + c.socket + ")");
  if (rc != 0 || !o.reload) return rc;
  return reload_daemon(raw, output);
}

}  // namespace att::ctl
