// SPDX-License-Identifier: MIT
#include "mavlink_codec.hpp"

#include <cstring>

namespace att::io::mavlink {
namespace {

// Little-endian writer over a payload buffer.
struct Writer {
  std::uint8_t* p;
  std::size_t n = 0;
  void u8(std::uint8_t v) { p[n++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v));
    u32(static_cast<std::uint32_t>(v >> 32));
  }
  void f32(float v) {  // IEEE 754 binary32, as every MAVLink float
    std::uint32_t bits = 0;
    static_assert(sizeof bits == sizeof v);
    std::memcpy(&bits, &v, sizeof bits);
    u32(bits);
  }
};

}  // namespace

std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = byte ^ static_cast<std::uint8_t>(crc & 0xFF);
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

std::uint16_t crc_x25(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

std::size_t encode_frame(std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t payload_len, std::uint8_t seq, Endpoint from,
                         std::uint8_t* out) {
  if (payload_len > kMaxPayloadBytes) return 0;
  // MAVLink 2 sends no trailing zero bytes, but at least one payload byte.
  std::size_t len = payload_len;
  while (len > 1 && payload[len - 1] == 0) --len;
  out[0] = kStxV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat_flags: unsigned
  out[3] = 0;  // compat_flags
  out[4] = seq;
  out[5] = from.system_id;
  out[6] = from.component_id;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  if (len > 0) std::memcpy(out + kHeaderBytes, payload, len);
  std::uint16_t crc = crc_x25(out + 1, kHeaderBytes - 1 + len);
  crc = crc_accumulate(crc_extra, crc);
  out[kHeaderBytes + len] = static_cast<std::uint8_t>(crc);
  out[kHeaderBytes + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderBytes + len + 2;
}

std::size_t pack(const Heartbeat& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u32(m.custom_mode);
  w.u8(m.type);
  w.u8(m.autopilot);
  w.u8(m.base_mode);
  w.u8(m.system_status);
  w.u8(m.mavlink_version);
  return w.n;  // 9
}

std::size_t pack(const SysStatus& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u32(m.sensors_present);
  w.u32(m.sensors_enabled);
  w.u32(m.sensors_health);
  w.u16(m.load);
  w.u16(m.voltage_battery_mv);
  w.i16(m.current_battery_ca);
  w.u16(m.drop_rate_comm);
  w.u16(m.errors_comm);
  for (std::uint16_t e : m.errors_count) w.u16(e);
  w.u8(static_cast<std::uint8_t>(m.battery_remaining_pct));
  // extensions: onboard_control_sensors_{present,enabled,health}_extended
  for (int i = 0; i < 3; ++i) w.u32(0);
  return w.n;  // 31 + 12
}

std::size_t pack(const Attitude& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u32(m.time_boot_ms);
  w.f32(m.roll_rad);
  w.f32(m.pitch_rad);
  w.f32(m.yaw_rad);
  w.f32(m.rollspeed_rad_s);
  w.f32(m.pitchspeed_rad_s);
  w.f32(m.yawspeed_rad_s);
  return w.n;  // 28
}

std::size_t pack(const AttitudeQuaternion& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u32(m.time_boot_ms);
  for (float c : m.q) w.f32(c);
  w.f32(m.rollspeed_rad_s);
  w.f32(m.pitchspeed_rad_s);
  w.f32(m.yawspeed_rad_s);
  for (int i = 0; i < 4; ++i) w.f32(0.0f);  // extension repr_offset_q: none
  return w.n;                               // 32 + 16
}

std::size_t pack(const HighresImu& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u64(m.time_usec);
  for (float v : m.acc_m_s2) w.f32(v);
  for (float v : m.gyro_rad_s) w.f32(v);
  for (float v : m.mag_gauss) w.f32(v);
  w.f32(m.abs_pressure_hpa);
  w.f32(m.diff_pressure_hpa);
  w.f32(m.pressure_alt);
  w.f32(m.temperature_c);
  w.u16(m.fields_updated);
  w.u8(m.id);  // extension
  return w.n;  // 62 + 1
}

std::size_t pack(const Vibration& m, std::uint8_t* payload) {
  Writer w{payload};
  w.u64(m.time_usec);
  for (float v : m.vibration_m_s2) w.f32(v);
  for (std::uint32_t c : m.clipping) w.u32(c);
  return w.n;  // 32
}

}  // namespace att::io::mavlink
