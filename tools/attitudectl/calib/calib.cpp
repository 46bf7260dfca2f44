// SPDX-License-Identifier: MIT
#include "calib.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace att::calib {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void add_to_bin(Bin* b, const ImuSample& s) {
  if (b->n == 0) b->t_min_c = b->t_max_c = s.temp_c;
  ++b->n;
  b->sum_temp_c += s.temp_c;
  b->t_min_c = std::min(b->t_min_c, s.temp_c);
  b->t_max_c = std::max(b->t_max_c, s.temp_c);
  b->sum_gyro_dps += s.gyro_dps;
  b->sum_sq_gyro += s.gyro_dps.cwiseProduct(s.gyro_dps);
  b->sum_accel_g += s.accel_g;
}

// Least-squares slope of (t, y) pairs; 0 with fewer than two distinct times.
double slope(const std::vector<std::pair<double, double>>& ty) {
  if (ty.size() < 2) return 0.0;
  double mt = 0.0, my = 0.0;
  for (const auto& [t, y] : ty) mt += t, my += y;
  mt /= static_cast<double>(ty.size());
  my /= static_cast<double>(ty.size());
  double sty = 0.0, stt = 0.0;
  for (const auto& [t, y] : ty) sty += (t - mt) * (y - my), stt += (t - mt) * (t - mt);
  return stt > 0.0 ? sty / stt : 0.0;
}

double eval_poly(const std::vector<double>& poly, double t) {
  double b = 0.0;
  for (auto it = poly.rbegin(); it != poly.rend(); ++it) b = b * t + *it;
  return b;
}

}  // namespace

Calibrator::Calibrator(const CalibParams& params) : p_(params) {}

void Calibrator::add(const ImuSample& s) {
  // A window ends after window_s, or early at a time step backwards or over window_s
  // (a gap in the recording: the two sides are not one still stretch).
  if (!current_.samples.empty()) {
    const double t0 = current_.samples.front().t_s, tl = current_.samples.back().t_s;
    if (s.t_s - t0 >= p_.window_s || s.t_s < tl || s.t_s - tl > p_.window_s) close_window();
  }
  current_.samples.push_back(s);
  ++samples_;
  temp_c_ = s.temp_c;
}

void Calibrator::finish() {
  // A last window shorter than half a window is too short to classify (its mean's noise
  // alone can pass accel_change_max_g): its samples are discarded, no motion segment.
  if (!current_.samples.empty()) {
    const double len_s = current_.samples.back().t_s - current_.samples.front().t_s;
    if (len_s < 0.5 * p_.window_s) {
      reject(current_);
      current_ = Window{};
    } else {
      close_window();
    }
  }
  if (pending_) commit(*pending_);
  pending_.reset();
}

bool Calibrator::is_motion(const Window& w) const {
  const auto n = static_cast<double>(w.samples.size());
  Vec3 var = Vec3::Zero();
  for (const auto& s : w.samples) var += (s.gyro_dps - w.mean_gyro).cwiseAbs2();
  if (n > 1 && (var / (n - 1)).cwiseSqrt().maxCoeff() > p_.gyro_std_max_dps) return true;
  if (still_gyro_) {
    const double age_s = std::max(0.0, w.samples.front().t_s - still_gyro_t_s_);
    const double limit = p_.gyro_change_max_dps + p_.gyro_drift_dps_per_s * age_s;
    if ((w.mean_gyro - *still_gyro_).cwiseAbs().maxCoeff() > limit) return true;
  }
  return prev_accel_ && (w.mean_accel - *prev_accel_).norm() > p_.accel_change_max_g;
}

void Calibrator::close_window() {
  Window w = std::move(current_);
  current_ = Window{};
  const auto n = static_cast<double>(w.samples.size());
  for (const auto& s : w.samples) {
    w.mean_gyro += s.gyro_dps / n;
    w.mean_accel += s.accel_g / n;
    w.mean_temp_c += s.temp_c / n;
  }
  w.motion = is_motion(w);
  const double t_end = w.samples.back().t_s;
  prev_accel_ = w.mean_accel;  // orientation may change for good: compare neighbours
  temp_history_.emplace_back(t_end, w.mean_temp_c);
  while (!temp_history_.empty() && temp_history_.front().first < t_end - p_.rate_window_s)
    temp_history_.erase(temp_history_.begin());
  last_motion_ = w.motion;

  if (w.motion) {
    if (pending_) reject(*pending_);  // guard before the segment
    pending_.reset();
    if (prev_motion_ && !segments_.empty()) {
      segments_.back().t_end_s = t_end;
      segments_.back().samples += w.samples.size();
    } else {
      segments_.push_back({w.samples.front().t_s, t_end, w.samples.size()});
    }
    reject(w);
  } else if (prev_motion_) {
    reject(w);  // guard after the segment; not a reference either
  } else {
    if (pending_) commit(*pending_);
    still_gyro_ = w.mean_gyro;
    still_gyro_t_s_ = t_end;
    pending_ = std::move(w);
  }
  prev_motion_ = last_motion_;
}

void Calibrator::commit(const Window& w) {
  for (const auto& s : w.samples) {
    add_to_bin(&bins_[static_cast<long>(std::floor(s.temp_c / p_.bin_c))], s);
    if (p_.two_point_c) {
      const double half = 0.5 * p_.bin_c;
      if (std::fabs(s.temp_c - p_.two_point_c->first) <= half) add_to_bin(&probes_[0], s);
      if (std::fabs(s.temp_c - p_.two_point_c->second) <= half) add_to_bin(&probes_[1], s);
    }
  }
  accepted_ += w.samples.size();
}

Progress Calibrator::progress() const {
  Progress p;
  p.samples = samples_;
  p.accepted = accepted_;
  p.rejected = rejected_;
  p.temp_c = temp_c_;
  p.rate_c_per_min = 60.0 * slope(temp_history_);
  p.motion = last_motion_;
  p.motion_segments = segments_.size();
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& [k, b] : bins_) {
    if (b.n < p_.min_bin_samples) continue;
    if (p.bins == 0) p.bin_min_samples = p.bin_max_samples = b.n;
    ++p.bins;
    p.bin_min_samples = std::min(p.bin_min_samples, b.n);
    p.bin_max_samples = std::max(p.bin_max_samples, b.n);
    lo = std::min(lo, b.t_min_c);
    hi = std::max(hi, b.t_max_c);
  }
  p.span_c = p.bins ? hi - lo : 0.0;
  return p;
}

std::optional<FitResult> Calibrator::fit(std::string* error) const {
  std::vector<const Bin*> used;
  for (const auto& [k, b] : bins_)
    if (b.n >= p_.min_bin_samples) used.push_back(&b);
  const auto need = static_cast<std::size_t>(std::max(p_.order, 0)) + 1;
  if (used.size() < need) {
    *error = "only " + std::to_string(used.size()) + " temperature bin(s) of " +
             fmt("%g", p_.bin_c) + " degC with at least " + std::to_string(p_.min_bin_samples) +
             " still samples; order " + std::to_string(p_.order) + " needs " +
             std::to_string(need) +
             " (record over a wider temperature range, or keep the sensor still)";
    return std::nullopt;
  }
  FitResult r;
  r.method = "least squares, order " + std::to_string(p_.order) + ", bins of " +
             fmt("%g", p_.bin_c) + " degC";
  r.t_min_c = INFINITY;
  r.t_max_c = -INFINITY;
  std::vector<double> temps;
  std::array<std::vector<double>, 3> bias;
  Vec3 ss = Vec3::Zero();  // within-bin sum of squares, (deg/s)^2
  for (const Bin* b : used) {
    const Vec3 m = b->mean_gyro_dps();
    temps.push_back(b->mean_temp_c());
    for (int i = 0; i < 3; ++i) bias[static_cast<std::size_t>(i)].push_back(m[i]);
    r.points.push_back({b->mean_temp_c(), m, b->n});
    r.t_min_c = std::min(r.t_min_c, b->t_min_c);
    r.t_max_c = std::max(r.t_max_c, b->t_max_c);
    r.samples += b->n;
    ss += (b->sum_sq_gyro - static_cast<double>(b->n) * m.cwiseProduct(m)).cwiseMax(0.0);
  }
  const double dof = static_cast<double>(r.samples) - static_cast<double>(used.size());
  for (std::size_t i = 0; i < 3; ++i) {
    auto f = fit_poly(temps, bias[i], p_.order, error);
    if (!f) return std::nullopt;
    AxisFit& a = r.axes[i];
    a.poly = f->poly;
    a.residual_rms_dps = f->residual_rms;
    for (std::size_t j = 0; j < temps.size(); ++j)
      a.residual_max_dps =
          std::max(a.residual_max_dps, std::fabs(bias[i][j] - eval_poly(a.poly, temps[j])));
    a.noise_std_dps = dof > 0 ? std::sqrt(ss[static_cast<Eigen::Index>(i)] / dof) : 0.0;
  }
  return r;
}

std::optional<FitResult> Calibrator::fit_two_point(std::string* error) const {
  if (!p_.two_point_c) {
    *error = "no two-point temperatures given";
    return std::nullopt;
  }
  const auto [t1, t2] = *p_.two_point_c;
  if (std::fabs(t2 - t1) <= p_.bin_c) {
    *error = "two-point temperatures " + fmt("%g", t1) + " and " + fmt("%g", t2) +
             " degC must be more than one bin (" + fmt("%g", p_.bin_c) + " degC) apart";
    return std::nullopt;
  }
  const Progress pr = progress();
  for (std::size_t k = 0; k < 2; ++k) {
    if (probes_[k].n >= p_.min_bin_samples) continue;
    const double t = k == 0 ? t1 : t2;
    *error = "only " + std::to_string(probes_[k].n) + " still samples within +-" +
             fmt("%g", 0.5 * p_.bin_c) + " degC of " + fmt("%g", t) + " degC (need " +
             std::to_string(p_.min_bin_samples) + ")";
    if (pr.bins) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& [key, b] : bins_) lo = std::min(lo, b.t_min_c), hi = std::max(hi, b.t_max_c);
      *error += "; the still samples cover " + fmt("%.2f", lo) + ".." + fmt("%.2f", hi) + " degC";
    }
    return std::nullopt;
  }
  FitResult r;
  r.method = "two-point at " + fmt("%g", t1) + " and " + fmt("%g", t2) + " degC (+-" +
             fmt("%g", 0.5 * p_.bin_c) + ")";
  const std::array<double, 2> temps = {probes_[0].mean_temp_c(), probes_[1].mean_temp_c()};
  for (std::size_t k = 0; k < 2; ++k) {
    r.points.push_back({temps[k], probes_[k].mean_gyro_dps(), probes_[k].n});
    r.samples += probes_[k].n;
  }
  for (int i = 0; i < 3; ++i) {
    const std::array<double, 2> b = {r.points[0].bias_dps[i], r.points[1].bias_dps[i]};
    auto f = fit_poly(temps, b, 1, error);
    if (!f) return std::nullopt;
    r.axes[static_cast<std::size_t>(i)].poly = f->poly;
  }
  // The file's range is what the recording covered (the line is used over all of it).
  r.t_min_c = std::min(temps[0], temps[1]);
  r.t_max_c = std::max(temps[0], temps[1]);
  for (const auto& [key, b] : bins_) {
    if (b.n < p_.min_bin_samples) continue;
    r.t_min_c = std::min(r.t_min_c, b.t_min_c);
    r.t_max_c = std::max(r.t_max_c, b.t_max_c);
  }
  return r;
}

std::optional<AccelDriftFit> Calibrator::fit_accel_drift(std::string* why) const {
  const auto fail = [&](const std::string& m) -> std::optional<AccelDriftFit> {
    *why = m;
    return std::nullopt;
  };
  if (!segments_.empty())
    return fail("the board moved (" + std::to_string(segments_.size()) +
                " motion segment(s) rejected): the offset drift needs one unbroken rest, in "
                "which the tilt cannot change");
  std::vector<const Bin*> used;
  for (const auto& [k, b] : bins_)
    if (b.n >= p_.min_bin_samples) used.push_back(&b);
  const auto need = static_cast<std::size_t>(std::max(p_.order, 0)) + 1;
  if (used.size() < need)
    return fail("only " + std::to_string(used.size()) + " temperature bin(s); order " +
                std::to_string(p_.order) + " needs " + std::to_string(need));
  // Each bin one point, as for the gyro.
  Vec3 mean = Vec3::Zero();
  for (const Bin* b : used) mean += b->mean_accel_g() / static_cast<double>(used.size());
  AccelDriftFit r;
  const double norm = mean.norm();
  r.z_up = mean.z() >= 0.0;
  r.tilt_deg = norm > 0.0
                   ? std::acos(std::min(1.0, std::fabs(mean.z()) / norm)) * 180.0 / std::numbers::pi
                   : 90.0;
  if (!(r.tilt_deg <= p_.accel_level_max_deg)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the board is not level: its mean accel (%.3f, %.3f, %.3f) g is %.1f deg from "
                  "chip +-Z (more than %g deg)",
                  mean.x(), mean.y(), mean.z(), r.tilt_deg, p_.accel_level_max_deg);
    return fail(buf);
  }
  std::vector<double> temps;
  std::array<std::vector<double>, 3> accel;
  r.drift.t_min_c = INFINITY;
  r.drift.t_max_c = -INFINITY;
  for (const Bin* b : used) {
    temps.push_back(b->mean_temp_c());
    for (int i = 0; i < 3; ++i) accel[static_cast<std::size_t>(i)].push_back(b->mean_accel_g()[i]);
    r.drift.t_min_c = std::min(r.drift.t_min_c, b->t_min_c);
    r.drift.t_max_c = std::max(r.drift.t_max_c, b->t_max_c);
  }
  r.drift.t_ref_c = std::clamp(p_.accel_ref_c, r.drift.t_min_c, r.drift.t_max_c);
  r.points = used.size();
  for (std::size_t i = 0; i < 3; ++i) {
    std::string err;
    auto f = fit_poly(temps, accel[i], p_.order, &err);
    if (!f) return fail(err);
    // d(t_ref) = 0: the file then reads as the change from the reference.
    f->poly[0] -= eval_poly(f->poly, r.drift.t_ref_c);
    double slope = 0.0, p = 1.0;  // d'(t_ref) = sum k c_k t^(k-1)
    for (std::size_t k = 1; k < f->poly.size(); ++k, p *= r.drift.t_ref_c)
      slope += static_cast<double>(k) * f->poly[k] * p;
    const auto e = static_cast<Eigen::Index>(i);
    r.slope_g_per_c[e] = slope;
    r.residual_rms_g[e] = f->residual_rms;
    r.drift.poly[i] = std::move(f->poly);
  }
  AccelCal c;
  c.temp = r.drift;
  if (const auto v = find_implausible_accel_cal(c))
    return fail("implausible: accel." + v->key + ": " + fmt("%.6g", v->value) + " " + v->rule);
  return r;
}

Tempcal to_tempcal(const FitResult& fit) {
  Tempcal cal;
  for (std::size_t i = 0; i < 3; ++i)
    cal.gyro[i] =
        AxisTempcal{fit.axes[i].poly, fit.t_min_c, fit.t_max_c, fit.axes[i].residual_rms_dps};
  return cal;
}

std::string fit_report(const FitResult& fit) {
  std::ostringstream o;
  static constexpr char kAxes[] = {'x', 'y', 'z'};
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisFit& a = fit.axes[i];
    o << "gyro " << kAxes[i] << ": b(T) =";
    for (std::size_t j = 0; j < a.poly.size(); ++j) {
      o << (j ? (a.poly[j] < 0 ? " - " : " + ") : " ")
        << fmt("%.6g", j ? std::fabs(a.poly[j]) : a.poly[j]);
      if (j == 1) o << " T";
      if (j > 1) o << " T^" << j;
    }
    o << " deg/s";
    if (fit.points.size() > 2)
      o << "; residual RMS " << fmt("%.4f", a.residual_rms_dps) << " deg/s (max "
        << fmt("%.4f", a.residual_max_dps) << "), noise " << fmt("%.4f", a.noise_std_dps)
        << " deg/s";
    o << "\n";
  }
  o << "range " << fmt("%.2f", fit.t_min_c) << ".." << fmt("%.2f", fit.t_max_c) << " degC ("
    << fmt("%.2f", fit.t_max_c - fit.t_min_c) << " degC), " << fit.points.size() << " points, "
    << fit.samples << " still samples; " << fit.method << "\n";
  return o.str();
}

std::string accel_drift_report(const AccelDriftFit& fit) {
  std::ostringstream o;
  static constexpr char kAxes[] = {'x', 'y', 'z'};
  for (int i = 0; i < 3; ++i)
    o << "accel " << kAxes[i] << ": offset drift " << fmt("%+.4f", 1e3 * fit.slope_g_per_c[i])
      << " mg/degC at " << fmt("%.2f", fit.drift.t_ref_c) << " degC; residual RMS "
      << fmt("%.4f", 1e3 * fit.residual_rms_g[i]) << " mg\n";
  o << "accel: level within " << fmt("%.2f", fit.tilt_deg) << " deg of chip "
    << (fit.z_up ? "+Z" : "-Z") << " up: x and y see their offset alone, z its offset "
    << (fit.z_up ? "plus" : "minus") << " its sensitivity's drift; " << fit.points
    << " points over " << fmt("%.2f", fit.drift.t_min_c) << ".." << fmt("%.2f", fit.drift.t_max_c)
    << " degC, reference " << fmt("%.2f", fit.drift.t_ref_c) << " degC\n";
  return o.str();
}

std::string motion_report(const Calibrator& cal) {
  const Progress pr = cal.progress();
  std::string o = "motion: " + std::to_string(cal.motion_segments().size()) +
                  " segment(s) rejected, " + std::to_string(pr.rejected) + " of " +
                  std::to_string(pr.samples) +
                  " samples discarded (with one guard window each side)\n";
  for (const auto& s : cal.motion_segments())
    o += "  motion " + fmt("%.2f", s.t_start_s) + ".." + fmt("%.2f", s.t_end_s) + " s (" +
         std::to_string(s.samples) + " samples)\n";
  return o;
}

std::string fit_comment(const FitResult& fit, const std::string& source) {
  std::ostringstream o;
  o << "Gyro zero-rate drift over temperature, from attitudectl (" << fit.method << ")\n";
  o << "source: " << source << "; " << fit.samples << " still samples, " << fit.points.size()
    << " points\n";
  if (fit.points.size() > 2) {
    o << "residual RMS x/y/z: " << fmt("%.2f", 1e3 * fit.axes[0].residual_rms_dps) << " / "
      << fmt("%.2f", 1e3 * fit.axes[1].residual_rms_dps) << " / "
      << fmt("%.2f", 1e3 * fit.axes[2].residual_rms_dps) << " mdeg/s";
  }
  return o.str();
}

std::string fit_points_table(const FitResult& fit) {
  std::ostringstream o;
  o << "# temp_c bias_x_mdps bias_y_mdps bias_z_mdps samples\n";
  for (const auto& p : fit.points)
    o << fmt("%.4f", p.temp_c) << ' ' << fmt("%.4f", 1e3 * p.bias_dps.x()) << ' '
      << fmt("%.4f", 1e3 * p.bias_dps.y()) << ' ' << fmt("%.4f", 1e3 * p.bias_dps.z()) << ' ' << p.n
      << "\n";
  return o.str();
}

std::string fit_curve_table(const FitResult& fit, int n) {
  std::ostringstream o;
  o << "# temp_c fit_x_mdps fit_y_mdps fit_z_mdps\n";
  n = std::max(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = fit.t_min_c + (fit.t_max_c - fit.t_min_c) * k / (n - 1);
    o << fmt("%.4f", t);
    for (const auto& a : fit.axes) o << ' ' << fmt("%.4f", 1e3 * eval_poly(a.poly, t));
    o << "\n";
  }
  return o.str();
}

bool SeqGaps::add(std::uint64_t seq) {
  const auto prev = last;
  last = seq;
  if (!prev) return true;
  if (seq <= *prev) {
    ++gaps;  // backwards: the daemon restarted
    return false;
  }
  const std::uint64_t step = seq - *prev;
  if (step <= max_step) return true;
  ++gaps;
  const double lost = std::round(static_cast<double>(step) / nominal_step) - 1.0;
  missing += static_cast<std::uint64_t>(std::max(lost, 1.0));
  return false;
}

SeqGaps seq_gaps_for(double loop_rate_hz, double rate_hz) {
  SeqGaps g;
  if (rate_hz > 0.0 && loop_rate_hz > rate_hz) {
    g.nominal_step = loop_rate_hz / rate_hz;
    // The gate passes the sample nearest each due time: steps of floor/ceil(nominal),
    // one more with timestamp jitter.
    g.max_step = static_cast<std::uint64_t>(
        std::max(std::ceil(g.nominal_step), std::floor(1.5 * g.nominal_step)));
  }
  return g;
}

int csv_column(const std::string& header, const std::string& name) {
  std::istringstream in(header);
  int i = 0;
  for (std::string f; std::getline(in, f, ',');) {
    ++i;
    while (!f.empty() && (f.back() == '\r' || f.back() == ' ')) f.pop_back();
    if (f == name) return i;
  }
  return 0;
}

}  // namespace att::calib
