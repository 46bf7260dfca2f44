// SPDX-License-Identifier: MIT
#include "can_frames.hpp"

#include <cmath>

#include "flag_names.hpp"

namespace att::io {
namespace {

// Every flag must fit ATTITUDE.Status (bits 0..11) or RATES.StatusHigh (12..23);
// appending bit 24 needs a new layout.
constexpr bool flags_fit_status() {
  for (const auto& f : kFlagNames) {
    if (f.bit >= (1u << (2 * kCanStatusBits))) return false;
  }
  return true;
}
static_assert(flags_fit_status(), "att::Flag outgrew the CAN Status and StatusHigh signals");

constexpr int kCounterStartBit = 60;
constexpr std::uint32_t kStatusMask = (1u << kCanStatusBits) - 1u;  // one Status signal

can_frame empty_frame(CanMessage msg, std::uint32_t base_id) {
  can_frame f{};
  f.can_id = can_id_of(msg, base_id);
  f.can_dlc = 8;
  return f;
}

void put_signed(can_frame* f, int start_bit, int bits, double phys, double lsb) {
  const std::int64_t raw = can_scale_saturate(phys, lsb, bits, true);
  can_put_le(f->data, start_bit, bits, static_cast<std::uint64_t>(raw));
}

void put_triple(can_frame* f, const std::array<double, 3>& v, double lsb) {
  for (int i = 0; i < 3; ++i) put_signed(f, 16 * i, 16, v[static_cast<std::size_t>(i)], lsb);
}

void put_counter(can_frame* f, std::uint8_t counter) {
  can_put_le(f->data, kCounterStartBit, kCanCounterBits, counter & kCanCounterMask);
}

}  // namespace

bool can_base_id_valid(std::uint32_t base_id) {
  return base_id + (kCanMessageCount - 1) <= CAN_SFF_MASK;
}

canid_t can_id_of(CanMessage msg, std::uint32_t base_id) {
  return (base_id + static_cast<std::uint32_t>(msg)) & CAN_SFF_MASK;
}

std::int64_t can_scale_saturate(double phys, double lsb, int bits, bool is_signed) {
  if (std::isnan(phys)) return 0;
  const double lo = is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
  const double hi = is_signed ? std::ldexp(1.0, bits - 1) - 1.0 : std::ldexp(1.0, bits) - 1.0;
  double q = std::round(phys / lsb);
  if (q < lo) q = lo;
  if (q > hi) q = hi;
  return static_cast<std::int64_t>(q);
}

void can_put_le(std::uint8_t* data, int start_bit, int bits, std::uint64_t raw) {
  for (int i = 0; i < bits; ++i) {
    const int pos = start_bit + i;
    const auto mask = static_cast<std::uint8_t>(1u << (pos % 8));
    std::uint8_t& byte = data[pos / 8];
    if (((raw >> i) & 1u) != 0) {
      byte = static_cast<std::uint8_t>(byte | mask);
    } else {
      byte = static_cast<std::uint8_t>(byte & ~mask);
    }
  }
}

can_frame encode_attitude(const EulerDeg& angles, std::uint32_t flags, std::uint8_t counter,
                          std::uint32_t base_id) {
  can_frame f = empty_frame(CanMessage::attitude, base_id);
  put_signed(&f, 0, 16, angles.roll_deg, kCanAngleLsbDeg);
  put_signed(&f, 16, 16, angles.pitch_deg, kCanAngleLsbDeg);
  put_signed(&f, 32, 16, angles.yaw_deg, kCanAngleLsbDeg);
  can_put_le(f.data, 48, kCanStatusBits, flags & kStatusMask);
  put_counter(&f, counter);
  return f;
}

can_frame encode_attitude(const AttitudeSnapshot& s, std::uint8_t counter, std::uint32_t base_id) {
  return encode_attitude(euler_deg(s), s.flags, counter, base_id);
}

can_frame encode_rates(const AttitudeSnapshot& s, std::uint8_t counter, std::uint32_t base_id) {
  can_frame f = empty_frame(CanMessage::rates, base_id);
  put_triple(&f, s.rate_dps, kCanRateLsbDps);
  can_put_le(f.data, 48, kCanStatusBits, (s.flags >> kCanStatusBits) & kStatusMask);
  put_counter(&f, counter);
  return f;
}

can_frame encode_accel_temp(const AttitudeSnapshot& s, std::uint8_t counter,
                            std::uint32_t base_id) {
  can_frame f = empty_frame(CanMessage::accel_temp, base_id);
  put_triple(&f, s.accel_g, kCanAccelLsbG);
  put_signed(&f, 48, 12, s.temp_c, kCanTempLsbC);
  put_counter(&f, counter);
  return f;
}

can_frame encode_quaternion(const AttitudeSnapshot& s, std::uint8_t counter,
                            std::uint32_t base_id) {
  can_frame f = empty_frame(CanMessage::quaternion, base_id);
  const double sign = s.q_nb[0] < 0.0 ? -1.0 : 1.0;
  for (int i = 0; i < 4; ++i)
    put_signed(&f, kCanQuatBits * i, kCanQuatBits, sign * s.q_nb[static_cast<std::size_t>(i)],
               kCanQuatLsb);
  put_counter(&f, counter);
  return f;
}

can_frame encode_message(CanMessage msg, const AttitudeSnapshot& s, std::uint8_t counter,
                         std::uint32_t base_id) {
  switch (msg) {
    case CanMessage::attitude: return encode_attitude(s, counter, base_id);
    case CanMessage::rates: return encode_rates(s, counter, base_id);
    case CanMessage::accel_temp: return encode_accel_temp(s, counter, base_id);
    case CanMessage::quaternion: return encode_quaternion(s, counter, base_id);
  }
  return empty_frame(msg, base_id);
}

}  // namespace att::io
