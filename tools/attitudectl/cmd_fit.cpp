// SPDX-License-Identifier: MIT
// attitudectl fit: the temperature calibration fit offline, from a raw recording.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "calib/calib.hpp"
#include "commands.hpp"
#include "csv.hpp"
#include "output_file.hpp"
#include "tempcal_file.hpp"

namespace att::ctl {

namespace {

calib::CalibParams calib_params(const FitCommon& o) {
  calib::CalibParams p;
  p.order = o.order;
  p.bin_c = o.bin_c;
  return p;
}

// The accel offset drift from the same rest, into the output's [accel] (offset 0 and
// scale 1 when it has none: the drift alone is then removed). Reported on stdout and in
// *comment; when it cannot be fitted, why on stderr and nullopt (the gyro lines are
// written all the same, and an [accel.temp] already in the file stays).
std::optional<AccelCal> fit_accel_drift(const calib::Calibrator& cal, const Tempcal& existing,
                                        std::ostream& report, std::string* comment) {
  std::string why;
  const auto drift = cal.fit_accel_drift(&why);
  AccelCal accel = existing.accel.value_or(AccelCal{});
  if (drift) {
    accel.temp = drift->drift;
    if (const auto v = find_implausible_accel_cal(accel)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6g ", v->value);
      why = "with the file's [accel] it is implausible: accel." + v->key + ": " + buf + v->rule;
    }
  }
  if (!drift || !why.empty()) {
    const bool kept = existing.accel && existing.accel->temp;
    std::cerr << "attitudectl: accel offset drift not fitted: " << why << "; the gyro lines are "
              << (kept ? "written, the file's [accel.temp] kept" : "written") << "\n";
    return std::nullopt;
  }
  report << calib::accel_drift_report(*drift) << std::flush;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\n[accel.temp]: offset drift x/y/z %+.4f / %+.4f / %+.4f mg/degC from the same "
                "level rest (%.2f deg from chip Z), residual RMS %.4f / %.4f / %.4f mg",
                1e3 * drift->slope_g_per_c.x(), 1e3 * drift->slope_g_per_c.y(),
                1e3 * drift->slope_g_per_c.z(), drift->tilt_deg, 1e3 * drift->residual_rms_g.x(),
                1e3 * drift->residual_rms_g.y(), 1e3 * drift->residual_rms_g.z());
  *comment += buf;
  if (accel.offset_g == Vec3::Zero() && accel.scale == Vec3::Ones() && !accel.matrix)
    *comment +=
        "\n[accel]: offset 0, scale 1 (no six-face calibration): the drift alone is "
        "removed, relative to t_ref";
  return accel;
}

}  // namespace

int write_tempcal_fit(const calib::Calibrator& cal, const FitCommon& o, bool two_point,
                      const std::string& source, calib::FitResult* out) {
  std::string err;
  auto fit = two_point ? cal.fit_two_point(&err) : cal.fit(&err);
  if (!fit) {
    std::cerr << "attitudectl: " << source << ": cannot fit: " << err << "\n";
    return 1;
  }
  if (out) *out = *fit;
  // With --output - the file goes to standard output, the report to standard error.
  std::ostream& report = is_stdout(o.output) ? std::cerr : std::cout;
  report << calib::fit_report(*fit) << std::flush;
  const double span = fit->t_max_c - fit->t_min_c;
  if (span < o.min_span_c) {
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "the temperature span %.2f degC (%.2f..%.2f) is narrower than --min-span %.1f degC", span,
        fit->t_min_c, fit->t_max_c, o.min_span_c);
    if (!o.force) {
      std::cerr << "attitudectl: " << buf << ": " << o.output
                << " not written (a fit over a narrow range extrapolates badly; use --force to "
                   "write it anyway)\n";
      return 1;
    }
    std::cerr << "attitudectl: warning: " << buf << "; written anyway (--force)\n";
  }
  // One file describes one unit: the tables already in the output stay ([accel] gains
  // the drift; its offset, scale or matrix and temp_c are kept).
  const auto existing = load_output_tempcal(o.output, &err);
  if (!existing) {
    std::cerr << "attitudectl: " << err << ": " << o.output << " not overwritten\n";
    return 1;
  }
  Tempcal cal_out = *existing;
  cal_out.gyro = calib::to_tempcal(*fit).gyro;
  std::string comment = calib::fit_comment(*fit, source);
  if (const auto accel = fit_accel_drift(cal, *existing, report, &comment)) cal_out.accel = *accel;
  if (!write_output(o.output, format_tempcal(cal_out, comment), &err)) {
    std::cerr << "attitudectl: " << err << "\n";
    return 1;
  }
  std::cerr << "wrote " << (is_stdout(o.output) ? "standard output" : o.output) << "\n";
  return 0;
}

int run_fit(const FitOptions& o) {
  calib::CalibParams p = calib_params(o.fit);
  const bool two_point = !o.two_point.empty();
  if (two_point) p.two_point_c = std::pair{o.two_point[0], o.two_point[1]};
  std::string name;
  int rc = 0;
  std::FILE* in = open_input(o.input, {o.fit.output, o.plot}, &name, &rc);
  if (!in) return rc;
  RawCsvReader reader(in, name);
  calib::Calibrator cal(p);
  ImuSample s;
  while (reader.next(&s)) cal.add(s);
  close_input(in);
  if (!reader.error().empty()) {
    std::cerr << "attitudectl: " << reader.error() << "\n";
    return 1;
  }
  cal.finish();
  if (cal.progress().samples == 0) {
    std::cerr << "attitudectl: " << name << ": no samples\n";
    return 1;
  }
  std::cerr << calib::motion_report(cal);
  calib::FitResult fit;
  rc = write_tempcal_fit(cal, o.fit, two_point, name, &fit);
  if (rc != 0 && fit.axes[0].poly.empty()) return rc;
  if (!o.plot.empty()) {
    const int prc = plot_fit(fit, o.plot);
    if (rc == 0) return prc;
  }
  return rc;
}

}  // namespace att::ctl
