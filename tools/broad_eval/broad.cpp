// SPDX-License-Identifier: MIT
#include "broad.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string_view>

#include "attitude/flags.hpp"
#include "attitude/mounting.hpp"
#include "attitude/pipeline.hpp"
#include "attitude/units.hpp"

namespace att::broad {
namespace {

// Comma-separated fields of one line (a trailing '\r' is dropped).
std::vector<std::string_view> split_csv(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// Whole field as a double; "nan" is accepted.
bool parse_double(std::string_view f, double* out) {
  while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
  while (!f.empty() && f.back() == ' ') f.remove_suffix(1);
  if (f.empty()) return false;
  const auto r = std::from_chars(f.data(), f.data() + f.size(), *out);
  return r.ec == std::errc{} && r.ptr == f.data() + f.size();
}

// A CSV file read line by line, with its header mapped to column indices.
class CsvFile {
 public:
  CsvFile(const std::string& path, std::string* error) : path_(path), in_(path), error_(error) {}

  // Reads the header and looks up `names`; false (error set) when one is missing.
  bool header(const std::vector<std::string_view>& names, std::vector<std::size_t>* columns) {
    if (!in_) return fail("cannot open file");
    if (!next_line()) return fail("empty file, no header");
    const std::vector<std::string_view> head = split_csv(line_);
    columns->clear();
    for (const std::string_view name : names) {
      std::size_t i = 0;
      while (i < head.size() && head[i] != name) ++i;
      if (i == head.size()) return fail("missing column \"" + std::string(name) + "\"");
      columns->push_back(i);
    }
    width_ = head.size();
    return true;
  }

  // Next data row (blank lines skipped); false at end of file.
  bool row(std::vector<std::string_view>* fields) {
    while (next_line()) {
      if (line_.empty() || line_ == "\r") continue;
      *fields = split_csv(line_);
      return true;
    }
    return false;
  }
  // A row is malformed when it has a different number of fields than the header.
  bool check_width(const std::vector<std::string_view>& fields) {
    return fields.size() == width_ || fail("expected " + std::to_string(width_) + " fields, got " +
                                           std::to_string(fields.size()));
  }
  bool number(const std::vector<std::string_view>& fields, std::size_t col, double* out) {
    return parse_double(fields[col], out) ||
           fail("not a number: \"" + std::string(fields[col]) + "\"");
  }
  bool fail(const std::string& what) {
    if (error_) *error_ = path_ + ":" + std::to_string(line_no_) + ": " + what;
    return false;
  }

 private:
  bool next_line() {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    return true;
  }
  std::string path_;
  std::ifstream in_;
  std::string* error_;
  std::string line_;
  std::size_t line_no_ = 0;
  std::size_t width_ = 0;
};

std::string file_stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string stem = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = stem.rfind('.');
  return dot == std::string::npos ? stem : stem.substr(0, dot);
}

}  // namespace

std::optional<Trial> read_trial_csv(const std::string& path, std::string* error) {
  CsvFile csv(path, error);
  std::vector<std::size_t> col;
  if (!csv.header({"t_s", "gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s", "acc_x_m_s2", "acc_y_m_s2",
                   "acc_z_m_s2", "opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement", "mag_x_uT",
                   "mag_y_uT", "mag_z_uT"},
                  &col)) {
    return std::nullopt;
  }
  Trial trial;
  trial.name = file_stem(path);
  std::vector<std::string_view> f;
  double v[15];
  while (csv.row(&f)) {
    if (!csv.check_width(f)) return std::nullopt;
    for (std::size_t i = 0; i < col.size(); ++i) {
      if (!csv.number(f, col[i], &v[i])) return std::nullopt;
    }
    if (!std::isfinite(v[0])) return csv.fail("non-finite t_s"), std::nullopt;
    if (v[11] != 0.0 && v[11] != 1.0) return csv.fail("movement must be 0 or 1"), std::nullopt;
    ImuSample s;
    s.t_s = v[0];
    s.gyro_dps = Vec3(v[1], v[2], v[3]) * kDegPerRad;
    s.accel_g = Vec3(v[4], v[5], v[6]) / kStandardGravity;
    s.temp_c = std::nan("");  // BROAD has no temperature channel
    trial.samples.push_back(s);
    trial.q_es.emplace_back(v[7], v[8], v[9], v[10]);
    trial.movement.push_back(v[11] == 1.0);
    trial.mag_uT.emplace_back(v[12], v[13], v[14]);
  }
  if (trial.samples.empty()) return csv.fail("no data rows"), std::nullopt;
  return trial;
}

Eigen::Quaterniond ned_to_enu(const Eigen::Quaterniond& q_ns) {
  // v_E = (v_N.y, v_N.x, -v_N.z): a 180 deg turn about (1, 1, 0) / sqrt(2).
  const Eigen::Quaterniond q_en(0.0, std::numbers::sqrt2 / 2.0, std::numbers::sqrt2 / 2.0, 0.0);
  return q_en * q_ns;
}

double inclination_error_rad(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_opt) {
  const Eigen::Quaterniond e = q_est.normalized() * q_opt.normalized().inverse();
  const double c = std::sqrt(e.w() * e.w() + e.z() * e.z());
  return 2.0 * std::acos(std::min(c, 1.0));
}

double total_error_rad(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_opt) {
  const Eigen::Quaterniond e = q_est.normalized() * q_opt.normalized().inverse();
  return 2.0 * std::acos(std::min(std::abs(e.w()), 1.0));
}

double heading_error_rad(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_opt) {
  const Eigen::Quaterniond e = q_est.normalized() * q_opt.normalized().inverse();
  return 2.0 * std::atan(std::abs(e.z() / e.w()));
}

TrialResult evaluate(const Trial& trial, const FilterParams& filter, bool with_mag) {
  std::string error;
  PipelineParams params;
  params.mounting = *Mounting::from_matrix(Eigen::Matrix3d::Identity(), &error);
  params.filter = filter;
  Pipeline pipeline(params);

  TrialResult r;
  double sum_sq = 0.0, sum_sq_heading = 0.0, sum_sq_total = 0.0;
  for (std::size_t i = 0; i < trial.samples.size(); ++i) {
    pipeline.step(trial.samples[i]);
    if (with_mag) pipeline.step_mag(MagSample{trial.samples[i].t_s, trial.mag_uT[i]});
    if (!trial.movement[i]) continue;
    const Eigen::Quaterniond& q_opt = trial.q_es[i];
    if (!q_opt.coeffs().allFinite()) {
      ++r.nan_truth;
      continue;
    }
    const FilterOutput& out = pipeline.filter().last();
    const Eigen::Quaterniond q_est = ned_to_enu(out.q_nb);
    const double e = inclination_error_rad(q_est, q_opt);
    sum_sq += e * e;
    if (with_mag) {
      const double h = heading_error_rad(q_est, q_opt);
      const double t = total_error_rad(q_est, q_opt);
      sum_sq_heading += h * h;
      sum_sq_total += t * t;
      if (out.flags & kFlagMagDisturbed) ++r.mag_disturbed;
    }
    if (out.flags & kFlagYawUnreferenced) ++r.yaw_unreferenced;
    ++r.scored;
  }
  const auto rms_deg = [&](double ss) {
    return r.scored ? std::sqrt(ss / static_cast<double>(r.scored)) * kDegPerRad : 0.0;
  };
  r.incl_rmse_deg = rms_deg(sum_sq);
  r.heading_rmse_deg = rms_deg(sum_sq_heading);
  r.total_rmse_deg = rms_deg(sum_sq_total);
  return r;
}

StdCoverage std_coverage(const Trial& trial, const FilterParams& filter,
                         const UncertaintyParams& uncertainty) {
  std::string error;
  PipelineParams params;
  params.mounting = *Mounting::from_matrix(Eigen::Matrix3d::Identity(), &error);
  params.filter = filter;
  params.uncertainty = uncertainty;
  Pipeline pipeline(params);

  StdCoverage c;
  std::size_t components_in = 0, magnitudes_in = 0;
  double sum_sigma = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < trial.samples.size(); ++i) {
    const PipelineOutput out = pipeline.step(trial.samples[i]);
    if (!trial.movement[i]) continue;
    const Eigen::Quaterniond& q_opt = trial.q_es[i];
    if (!q_opt.coeffs().allFinite()) continue;
    // e = q_est q_opt^-1 in the earth frame; its swing about the vertical axis is the
    // inclination error, 2 acos(sqrt(w^2 + z^2)) as BROAD scores it.
    const Eigen::Quaterniond e = ned_to_enu(out.att.q_nb) * q_opt.conjugate();
    const double wz = std::hypot(e.w(), e.z());
    const Eigen::Quaterniond twist(e.w() / wz, 0.0, 0.0, e.z() / wz);
    Eigen::Quaterniond swing = e * twist.conjugate();
    if (swing.w() < 0.0) swing.coeffs() = -swing.coeffs();
    const Eigen::AngleAxisd aa(swing);
    const Eigen::Vector3d tilt = aa.axis() * aa.angle();  // horizontal, rad
    const double sigma = out.std.roll_deg / kDegPerRad;
    for (int k = 0; k < 2; ++k) components_in += std::abs(tilt[k]) <= 2.0 * sigma ? 1U : 0U;
    const double mag = inclination_error_rad(ned_to_enu(out.att.q_nb), q_opt);
    magnitudes_in += mag <= 2.0 * sigma ? 1U : 0U;
    sum_sigma += out.std.roll_deg;
    sum_sq += mag * mag;
    ++c.scored;
  }
  if (c.scored == 0) return c;
  const auto n = static_cast<double>(c.scored);
  c.within_2sigma = static_cast<double>(components_in) / (2.0 * n);
  c.magnitude_within_2sigma = static_cast<double>(magnitudes_in) / n;
  c.mean_sigma_deg = sum_sigma / n;
  c.incl_rmse_deg = std::sqrt(sum_sq / n) * kDegPerRad;
  return c;
}

std::optional<std::map<std::string, Reference>> read_reference_csv(const std::string& path,
                                                                   std::string* error) {
  CsvFile csv(path, error);
  std::vector<std::size_t> col;
  if (!csv.header({"trial", "vqf6d_incl_deg", "madgwick9d_incl_deg", "mahony9d_incl_deg",
                   "vqf9d_total_deg", "vqf9d_heading_deg", "vqf9d_incl_deg", "madgwick9d_total_deg",
                   "madgwick9d_heading_deg", "mahony9d_total_deg", "mahony9d_heading_deg"},
                  &col)) {
    return std::nullopt;
  }
  std::map<std::string, Reference> refs;
  std::vector<std::string_view> f;
  while (csv.row(&f)) {
    if (!csv.check_width(f)) return std::nullopt;
    // An empty cell is a figure that was not computed (trial not available): NaN.
    Reference ref;
    double* const out[10] = {&ref.vqf6d_deg,
                             &ref.madgwick9d_deg,
                             &ref.mahony9d_deg,
                             &ref.vqf9d_total_deg,
                             &ref.vqf9d_heading_deg,
                             &ref.vqf9d_incl_deg,
                             &ref.madgwick9d_total_deg,
                             &ref.madgwick9d_heading_deg,
                             &ref.mahony9d_total_deg,
                             &ref.mahony9d_heading_deg};
    for (std::size_t i = 0; i < 10; ++i) {
      if (f[col[i + 1]].empty()) {
        *out[i] = std::nan("");
      } else if (!csv.number(f, col[i + 1], out[i])) {
        return std::nullopt;
      }
    }
    refs[std::string(f[col[0]])] = ref;
  }
  return refs;
}

}  // namespace att::broad
