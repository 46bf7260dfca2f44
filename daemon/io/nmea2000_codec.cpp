// SPDX-License-Identifier: MIT
#include "nmea2000_codec.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace att::io::n2k {
namespace {

void put_le(std::uint64_t word, int bytes, std::uint8_t* at) {
  for (int i = 0; i < bytes; ++i) at[i] = static_cast<std::uint8_t>(word >> (8 * i));
}

// A signed field of `bytes` bytes: the highest two codes are "not available" (max) and
// "out of range" (max - 1). Returns false when it sent out of range.
bool put_signed(double value, double lsb, int bytes, std::uint8_t* at) {
  const double max_code = std::ldexp(1.0, 8 * bytes - 1) - 1.0;  // 0x7FFF
  if (std::isnan(value)) {
    put_le(static_cast<std::uint64_t>(max_code), bytes, at);
    return true;
  }
  const double raw = std::round(value / lsb);
  const bool ok = raw >= -max_code && raw <= max_code - 2.0;
  const auto code = static_cast<std::int64_t>(ok ? raw : max_code - 1.0);
  put_le(static_cast<std::uint64_t>(code), bytes, at);
  return ok;
}

bool put_unsigned(double value, double lsb, int bytes, std::uint8_t* at) {
  const double max_code = std::ldexp(1.0, 8 * bytes) - 1.0;  // 0xFFFF
  if (std::isnan(value)) {
    put_le(static_cast<std::uint64_t>(max_code), bytes, at);
    return true;
  }
  const double raw = std::round(value / lsb);
  const bool ok = raw >= 0.0 && raw <= max_code - 2.0;
  put_le(static_cast<std::uint64_t>(ok ? raw : max_code - 1.0), bytes, at);
  return ok;
}

constexpr double kAngleLsb_rad = 1e-4;
constexpr double kRateLsb_rad_s = 1e-6 / 32.0;

}  // namespace

Encoded encode_attitude(std::uint8_t sid, double yaw_rad, double pitch_rad, double roll_rad) {
  Encoded e;
  e.data.fill(0xFF);
  e.data[0] = sid;
  bool ok = put_signed(yaw_rad, kAngleLsb_rad, 2, &e.data[1]);
  ok &= put_signed(pitch_rad, kAngleLsb_rad, 2, &e.data[3]);
  ok &= put_signed(roll_rad, kAngleLsb_rad, 2, &e.data[5]);
  e.out_of_range = !ok;
  return e;
}

Encoded encode_rate_of_turn(std::uint8_t sid, double rate_rad_s) {
  Encoded e;
  e.data.fill(0xFF);
  e.data[0] = sid;
  e.out_of_range = !put_signed(rate_rad_s, kRateLsb_rad_s, 4, &e.data[1]);
  return e;
}

Encoded encode_vessel_heading(std::uint8_t sid, double heading_rad, double deviation_rad,
                              double variation_rad, HeadingReference reference) {
  Encoded e;
  e.data.fill(0xFF);
  e.data[0] = sid;
  // Heading is [0, 2 pi): a yaw in (-pi, pi] wraps.
  const double two_pi = 2.0 * std::numbers::pi;
  const double heading =
      std::isnan(heading_rad) ? heading_rad : std::fmod(heading_rad + two_pi, two_pi);
  bool ok = put_unsigned(heading, kAngleLsb_rad, 2, &e.data[1]);
  ok &= put_signed(deviation_rad, kAngleLsb_rad, 2, &e.data[3]);
  ok &= put_signed(variation_rad, kAngleLsb_rad, 2, &e.data[5]);
  e.data[7] = static_cast<std::uint8_t>(0xFCu | static_cast<unsigned>(reference));
  e.out_of_range = !ok;
  return e;
}

Payload encode_heartbeat(std::uint16_t interval_ms, std::uint8_t counter, bool fault) {
  Payload p;
  p.fill(0xFF);
  put_le(interval_ms, 2, &p[0]);
  p[2] = counter;
  // Bits 0-1, 2-3: controller 1 and 2 state 0 (error active); 4-5 equipment status;
  // 6-7 reserved (ones).
  p[3] = static_cast<std::uint8_t>(0xC0u | (fault ? 1u : 0u) << 4);
  return p;
}

std::array<std::uint8_t, kProductInformationBytes> product_information(
    const ProductInformation& p) {
  std::array<std::uint8_t, kProductInformationBytes> b{};
  b.fill(0xFF);
  put_le(p.nmea2000_version, 2, &b[0]);
  put_le(p.product_code, 2, &b[2]);
  const std::string* texts[4] = {&p.model_id, &p.software_version, &p.model_version,
                                 &p.serial_code};
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t n = std::min<std::size_t>(texts[i]->size(), 32);
    std::copy_n(texts[i]->begin(), n, b.begin() + static_cast<std::ptrdiff_t>(4 + 32 * i));
  }
  b[132] = p.certification_level;
  b[133] = p.load_equivalency;
  return b;
}

std::size_t fast_packet(const std::uint8_t* data, std::size_t n, std::uint8_t sequence,
                        Payload* out, std::size_t max_frames) {
  if (n > 223) return 0;
  const std::size_t frames = n <= 6 ? 1 : 1 + (n - 6 + 6) / 7;
  if (frames > max_frames) return 0;
  std::size_t at = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    Payload& p = out[f];
    p.fill(0xFF);
    p[0] = static_cast<std::uint8_t>((sequence & 7u) << 5 | (f & 31u));
    std::size_t k = 1;
    if (f == 0) p[k++] = static_cast<std::uint8_t>(n);
    for (; k < 8 && at < n; ++k) p[k] = data[at++];
  }
  return frames;
}

}  // namespace att::io::n2k
