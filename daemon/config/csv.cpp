// SPDX-License-Identifier: MIT
#include "csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace att {
namespace {

constexpr const char* kColumns[] = {"t_s",    "ax_g",   "ay_g",  "az_g",  "gx_dps", "gy_dps",
                                    "gz_dps", "temp_c", "mx_uT", "my_uT", "mz_uT"};

// Field i (0-based) of the row into *v; *empty (when given) set for an empty cell, which
// is then no error. Returns an error message or empty.
std::string parse_field(std::string field, int i, double* v, bool* empty) {
  while (!field.empty() && (field.back() == ' ' || field.back() == '\r')) field.pop_back();
  std::size_t lead = 0;
  while (lead < field.size() && field[lead] == ' ') ++lead;
  if (empty) *empty = lead == field.size();
  if (empty && *empty) return {};
  const std::string name = "field " + std::to_string(i + 1) + " " + kColumns[i];
  const char* s = field.c_str() + lead;
  char* stop = nullptr;
  errno = 0;
  *v = std::strtod(s, &stop);
  if (stop == s || *stop != '\0' || errno == ERANGE)
    return name + " (\"" + field + "\") is not a number";
  if (!std::isfinite(*v)) return name + " is not finite";
  // strtod also reads hex ("0x10" is 16) and "inf"/"nan" (not finite, above): only decimal digits,
  // a sign, a point and an exponent are a number here.
  if (std::strspn(s, "0123456789+-.eE") != std::strlen(s))
    return name + " (\"" + field + "\") is not a decimal number";
  return {};
}

}  // namespace

std::string parse_raw_csv_row(std::string_view row, bool mag_columns, ImuSample* out,
                              std::optional<MagSample>* mag) {
  const int n = mag_columns ? 11 : 8;
  double v[11] = {};
  int empty_mag = 0;
  std::size_t pos = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t end = row.find(',', pos);
    const bool last = i == n - 1;
    if (!last && end == std::string_view::npos)
      return "expected " + std::to_string(n) + " comma-separated fields, got " +
             std::to_string(i + 1);
    if (last && end != std::string_view::npos)
      return "expected " + std::to_string(n) + " fields, got more";
    bool empty = false;
    std::string e =
        parse_field(std::string(row.substr(pos, last ? std::string_view::npos : end - pos)), i,
                    &v[i], i >= 8 ? &empty : nullptr);
    if (!e.empty()) return e;
    empty_mag += empty ? 1 : 0;
    pos = end + 1;
  }
  if (empty_mag != 0 && empty_mag != 3)
    return "mx_uT,my_uT,mz_uT: " + std::to_string(empty_mag) +
           " of 3 cells empty (all three, or none on a row without a mag sample)";
  out->t_s = v[0];
  out->accel_g = Vec3(v[1], v[2], v[3]);
  out->gyro_dps = Vec3(v[4], v[5], v[6]);
  out->temp_c = v[7];
  if (mag) {
    mag->reset();
    if (mag_columns && empty_mag == 0) *mag = MagSample{v[0], Vec3(v[8], v[9], v[10])};
  }
  return {};
}

std::string parse_raw_csv_row(std::string_view row, ImuSample* out) {
  return parse_raw_csv_row(row, false, out, nullptr);
}

std::string RawCsvReader::implausible(const ImuSample& s, const std::optional<MagSample>& m) const {
  char buf[160];
  if (prev_line_ > 0 && !(s.t_s > prev_t_s_)) {
    std::snprintf(buf, sizeof buf, "t_s %.9g is not after %.9g on line %zu (%s)", s.t_s, prev_t_s_,
                  prev_line_, s.t_s == prev_t_s_ ? "duplicated" : "out of order");
    return buf;
  }
  for (int i = 0; i < 3; ++i)
    if (std::fabs(s.gyro_dps[i]) > kMaxPlausibleGyro_dps) {
      std::snprintf(buf, sizeof buf,
                    "%s %.6g is beyond +-%.0f deg/s (twice the largest gyro full scale)",
                    kColumns[4 + i], s.gyro_dps[i], kMaxPlausibleGyro_dps);
      return buf;
    }
  for (int i = 0; i < 3; ++i)
    if (std::fabs(s.accel_g[i]) > kMaxPlausibleAccel_g) {
      std::snprintf(buf, sizeof buf,
                    "%s %.6g is beyond +-%.0f g (twice the largest accel full scale)",
                    kColumns[1 + i], s.accel_g[i], kMaxPlausibleAccel_g);
      return buf;
    }
  if (s.temp_c < kMinPlausibleTemp_c || s.temp_c > kMaxPlausibleTemp_c) {
    std::snprintf(buf, sizeof buf,
                  "temp_c %.6g is outside %.0f .. %.0f degC (the chip's storage range, -40 .. 125, "
                  "with a margin)",
                  s.temp_c, kMinPlausibleTemp_c, kMaxPlausibleTemp_c);
    return buf;
  }
  for (int i = 0; m && i < 3; ++i)
    if (std::fabs(m->field_uT[i]) > kMaxPlausibleMag_uT) {
      std::snprintf(buf, sizeof buf,
                    "%s %.6g is beyond +-%.0f uT (twice the magnetometers' field range)",
                    kColumns[8 + i], m->field_uT[i], kMaxPlausibleMag_uT);
      return buf;
    }
  return {};
}

RawCsvReader::RawCsvReader(std::FILE* in, std::string name) : in_(in), name_(std::move(name)) {}

bool RawCsvReader::next(ImuSample* out) {
  std::optional<MagSample> dropped;
  return next(out, &dropped);
}

bool RawCsvReader::next(ImuSample* out, std::optional<MagSample>* mag) {
  mag->reset();
  if (!error_.empty()) return false;
  for (;;) {
    buf_.clear();
    int c;
    while ((c = std::fgetc(in_)) != EOF && c != '\n') {
      buf_.push_back(static_cast<char>(c));
      if (buf_.size() > 4096) {
        error_ = name_ + ":" + std::to_string(line_ + 1) + ": line longer than 4096 bytes";
        return false;
      }
    }
    if (c == EOF && buf_.empty()) {
      if (std::ferror(in_))
        error_ = name_ + ": read error: " + std::strerror(errno);
      else if (!header_done_)
        error_ = name_ + ": empty input, expected header " + kRawCsvHeader;
      return false;
    }
    ++line_;
    if (!buf_.empty() && buf_.back() == '\r') buf_.pop_back();
    if (!header_done_) {
      if (buf_ != kRawCsvHeader && buf_ != kRawCsvMagHeader) {
        error_ = name_ + ":" + std::to_string(line_) + ": expected header " + kRawCsvHeader +
                 " (or with ,mx_uT,my_uT,mz_uT)";
        return false;
      }
      header_done_ = true;
      mag_columns_ = buf_ == kRawCsvMagHeader;
      continue;
    }
    if (buf_.empty()) continue;  // tolerate blank lines (e.g. a trailing one)
    std::string e = parse_raw_csv_row(buf_, mag_columns_, out, mag);
    if (e.empty()) e = implausible(*out, *mag);
    if (!e.empty()) {
      mag->reset();
      error_ = name_ + ":" + std::to_string(line_) + ": " + e;
      return false;
    }
    prev_t_s_ = out->t_s;
    prev_line_ = line_;
    return true;
  }
}

}  // namespace att
