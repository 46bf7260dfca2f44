// SPDX-License-Identifier: MIT
// attitudectl accel-fit / accel-calibrate: the accelerometer's per-axis offset and scale
// from still poses on all six faces (with tilted poses too, the cross-axis terms when
// significant), offline from a recording or guided against the daemon's RAW stream,
// written into the [accel] section of the calibration file.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <numbers>
#include <optional>
#include <vector>

#include "calib/accel_fit.hpp"
#include "commands.hpp"
#include "csv.hpp"
#include "output_file.hpp"
#include "raw_stream.hpp"
#include "tempcal_file.hpp"

namespace att::ctl {
namespace {

std::string accel_comment(const calib::AccelFitResult& fit, const std::string& source) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "attituded calibration file\n[accel]: attitudectl six-face fit (%s), %s\nfrom %s: "
                "%zu still poses, %zu samples; residual of |a| - 1 g rms %.3f mg",
                fit.cross_axis ? "offset and symmetric 3x3" : "per-axis offset and scale",
                utc_timestamp().c_str(), source.c_str(), fit.poses, fit.samples,
                fit.residual_rms_g * 1e3);
  return buf;
}

// What the residual can say about the fit, on stderr. With as many poses as unknowns (6
// per-axis, 9 with the cross-axis terms) the model passes through every pose: its
// residual is 0 whatever the poses were, and checks nothing. With more, each pose mean
// averages at least a second and a half of samples, so its own noise is a small fraction
// of the per-sample noise (sigma / sqrt(n), n in the hundreds): a model that fits leaves
// a residual of that order. A residual rms above the per-sample sigma itself (noise_g,
// the largest axis's) is no noise: the poses disagree with each other (a visit with a
// different scale, a drift, a pose taken while moving).
void warn_accel_fit_quality(const calib::AccelFitResult& fit) {
  const std::size_t unknowns = fit.cross_axis ? 9 : 6;
  if (fit.poses <= unknowns) {
    std::cerr << "attitudectl: note: " << fit.poses << " poses for " << unknowns
              << " unknowns: the fit has no redundancy (its residual is 0 by construction and "
                 "checks nothing); visit a face again or add tilted poses to check it\n";
    return;
  }
  if (fit.residual_rms_g > fit.noise_g) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "attitudectl: warning: residual rms %.3f mg is above the samples' own noise "
                  "(%.3f mg rms): the poses disagree (a face visited with another scale or "
                  "offset, a drift, a pose taken while moving); check them before using the "
                  "fit\n",
                  fit.residual_rms_g * 1e3, fit.noise_g * 1e3);
    std::cerr << buf;
  }
}

// The fit, its report on stdout, and the [accel] section written atomically beside the
// [gyro.*] tables the output already holds (and its [accel.temp]). Returns an exit code.
int write_accel_fit(const std::vector<calib::Pose>& poses, const std::string& output,
                    const std::string& source) {
  std::string err;
  const auto fit = calib::fit_accel(poses, &err);
  if (!fit) {
    std::cerr << "attitudectl: " << source << ": cannot fit: " << err << "; " << output
              << " not written\n";
    return 1;
  }
  // With --output - the file goes to standard output, the report to standard error.
  (is_stdout(output) ? std::cerr : std::cout) << calib::accel_fit_report(*fit) << std::flush;
  warn_accel_fit_quality(*fit);
  auto cal = load_output_tempcal(output, &err);
  if (!cal) {
    std::cerr << "attitudectl: " << err << ": " << output << " not overwritten\n";
    return 1;
  }
  // The offset drift of `fit` stays: it is relative, and now taken from fit->cal.temp_c.
  const std::optional<AccelTempcal> drift = cal->accel ? cal->accel->temp : std::nullopt;
  cal->accel = fit->cal;
  cal->accel->temp = drift;
  if (const auto v = find_implausible_accel_cal(*cal->accel)) {
    std::cerr << "attitudectl: with the file's [accel.temp] the fit is implausible: accel."
              << v->key << ": " << v->value << " " << v->rule << "; " << output << " not written\n";
    return 1;
  }
  if (!write_output(output, format_tempcal(*cal, accel_comment(*fit, source)), &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  std::cerr << "wrote " << (is_stdout(output) ? "standard output" : output)
            << (cal->any() ? " (its [gyro.*] tables kept)" : "") << "\n";
  return 0;
}

// Tilted poses (off every face) count once per attitude: a pose within this angle of one
// already counted is the same rest again.
constexpr double kDistinctTiltDeg = 20.0;

bool is_new_tilt(const std::vector<Vec3>& seen, const Vec3& mean_g) {
  for (const Vec3& s : seen)
    if (std::acos(std::clamp(s.normalized().dot(mean_g.normalized()), -1.0, 1.0)) * 180.0 /
            std::numbers::pi <
        kDistinctTiltDeg)
      return false;
  return true;
}

// The distinct tilted poses among the detector's poses.
std::vector<Vec3> distinct_tilts(const calib::StillPoseDetector& still) {
  std::vector<Vec3> seen;
  for (const calib::Pose& p : still.poses())
    if (!p.face && is_new_tilt(seen, p.mean_g)) seen.push_back(p.mean_g);
  return seen;
}

std::string pose_line(const calib::Pose& p) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%-6s %7.2f..%7.2f s  %6zu samples  mean %+.4f %+.4f %+.4f g",
                p.face ? calib::face_name(*p.face) : "tilted", p.t_start_s, p.t_end_s, p.n,
                p.mean_g.x(), p.mean_g.y(), p.mean_g.z());
  return buf;
}

}  // namespace

int run_accel_fit(const AccelFitOptions& o) {
  std::string name;
  int rc = 0;
  std::FILE* in = open_input(o.input, {o.output}, &name, &rc);
  if (!in) return rc;
  RawCsvReader reader(in, name);
  calib::StillPoseDetector still(o.still);
  ImuSample s;
  while (reader.next(&s)) still.add(s);
  close_input(in);
  if (!reader.error().empty()) {
    std::cerr << "attitudectl: " << reader.error() << "; " << o.output << " not written\n";
    return 1;
  }
  still.finish();
  if (still.samples() == 0) {
    std::cerr << "attitudectl: " << name << ": no samples; " << o.output << " not written\n";
    return 1;
  }
  std::cerr << still.samples() << " samples, " << still.motion_samples() << " in motion, "
            << still.poses().size() << " still pose(s):\n";
  for (const auto& p : still.poses()) std::cerr << "  " << pose_line(p) << "\n";
  return write_accel_fit(still.poses(), o.output, name);
}

int run_accel_calibrate(const ClientOptions& c, const AccelCalibrateOptions& o) {
  std::string err;
  if (!check_output_writable(o.output, &err)) {
    std::cerr << "attitudectl: " << err << "; nothing recorded\n";
    return 1;
  }
  if (!load_tempcal_if_exists(o.output, &err)) {
    std::cerr << "attitudectl: " << err << ": " << o.output << " would not be overwritten\n";
    return 1;
  }
  RawStream raw;
  if (int rc = start_raw_stream(&raw, c.socket, o.rate_hz)) return rc;
  calib::StillParams p = o.still;
  calib::StillPoseDetector still(p);
  std::cerr << "Rest the board on each of its six faces in turn, in any order, still for "
            << o.dwell_s
            << " s each (a face is the chip axis that points up). Motion is left out. Ctrl-C "
               "stops and fits what was collected.\n";
  if (o.tilted > 0)
    std::cerr << "Then rest it still in " << o.tilted
              << " tilted poses (on an edge or a corner, each different) for the cross-axis "
                 "terms.\n";
  const bool tty = isatty(STDERR_FILENO) == 1;
  const double t0 = monotonic_s();
  double last_print = -1e9;
  bool printed_motion = false;
  std::size_t poses_seen = 0;
  const char* why = "interrupted";
  ImuSample s;
  for (;;) {
    const RunStep step = guided_run_step(raw, t0, o.max_duration_s, tty, &s, &why);
    if (step == RunStep::failed) return kExitNoDaemon;
    if (step == RunStep::done) break;
    if (step == RunStep::idle) continue;
    const double elapsed = monotonic_s() - t0;
    still.add(s);
    // A face not yet collected, held for dwell_s: take it now rather than at the next move.
    const auto face = still.current_face();
    if (face && still.face_counts()[*face] == 0 && still.current_still_s() >= o.dwell_s)
      still.close_pose();
    for (; poses_seen < still.poses().size(); ++poses_seen)
      std::cerr << (tty ? "\r\033[K" : "") << "got " << pose_line(still.poses()[poses_seen])
                << "\n";
    // A new tilted pose (off every face) held for dwell_s is taken too, when asked for.
    const std::vector<Vec3> tilts = distinct_tilts(still);
    const auto mean = still.current_mean_g();
    if (!face && mean && still.current_still_s() >= o.dwell_s &&
        static_cast<int>(tilts.size()) < o.tilted && is_new_tilt(tilts, *mean))
      still.close_pose();
    std::string missing = calib::missing_faces(still.face_counts());
    const int tilted_missing = o.tilted - static_cast<int>(distinct_tilts(still).size());
    if (missing.empty() && tilted_missing <= 0) {
      why =
          o.tilted > 0 ? "all six faces and the tilted poses collected" : "all six faces collected";
      break;
    }
    if (tilted_missing > 0)
      missing += (missing.empty() ? "missing: " : ", ") + std::to_string(tilted_missing) +
                 " tilted pose(s)";
    // A line every 0.25 s on a terminal; in a log every 2 s and at each start or end of
    // motion.
    if (elapsed - last_print >= (tty ? 0.25 : 2.0) || still.in_motion() != printed_motion) {
      last_print = elapsed;
      printed_motion = still.in_motion();
      char buf[200];
      if (still.in_motion())
        std::snprintf(buf, sizeof buf, "%5.0f s  MOTION", elapsed);
      else
        std::snprintf(buf, sizeof buf, "%5.0f s  still %4.1f s on %s", elapsed,
                      still.current_still_s(), face ? calib::face_name(*face) : "no face (tilted)");
      std::cerr << (tty ? "\r" : "") << buf << "  " << missing << (tty ? "\033[K" : "\n")
                << std::flush;
    }
  }
  still.finish();
  std::cerr << (tty ? "\n" : "") << "stopped: " << why << "; " << still.poses().size()
            << " still pose(s), " << still.motion_samples() << " samples in motion left out\n";
  if (raw.gaps().gaps)
    std::cerr << "attitudectl: warning: " << raw.gaps().gaps << " seq gap(s) in the RAW stream (~"
              << raw.gaps().missing << " samples missed)\n";
  const int rc =
      write_accel_fit(still.poses(), o.output, "attituded RAW stream (" + c.socket + ")");
  if (rc != 0 || !o.reload) return rc;
  return reload_daemon(raw, o.output);
}

}  // namespace att::ctl
