// SPDX-License-Identifier: MIT
#pragma once
// MAVLink 2 framing and the common.xml messages attituded sends. Pure: bytes in a
// caller's buffer, no socket, no allocation.
//
// Frame (MAVLink 2, unsigned): STX 0xFD, len, incompat_flags 0, compat_flags 0, seq,
// sysid, compid, msgid (24 bit little-endian), payload (len bytes), checksum (CRC-16/MCRF4XX
// "X.25" over everything after STX, then the message's CRC_EXTRA; little-endian).
// Payload fields are little-endian in wire order: the base fields sorted by type size,
// largest first (stable), then the extension fields in XML order. MAVLink 2 drops the
// payload's trailing zero bytes (at least one byte stays); receivers zero-fill.
//
// Frames: MAVLink and attituded agree, body FRD and earth NED; angles in rad, rates in
// rad/s, accelerations in m/s^2, quaternion w, x, y, z (body -> NED).
#include <array>
#include <cstddef>
#include <cstdint>

namespace att::io::mavlink {

inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::size_t kHeaderBytes = 10;  // STX .. msgid
inline constexpr std::size_t kMaxPayloadBytes = 255;
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + kMaxPayloadBytes + 2;

struct Endpoint {
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 200;  // MAV_COMP_ID_IMU
};

// CRC-16/MCRF4XX (poly 0x1021 reflected, init 0xFFFF), MAVLink's "x25" checksum.
std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc);
std::uint16_t crc_x25(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

// A v2 frame from a full payload (trailing zeros are dropped here). Returns the frame's
// size in bytes (<= kMaxFrameBytes), 0 when payload_len exceeds kMaxPayloadBytes.
std::size_t encode_frame(std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t payload_len, std::uint8_t seq, Endpoint from,
                         std::uint8_t* out);

// enums from minimal.xml / common.xml
inline constexpr std::uint8_t kMavTypeGeneric = 0;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;
inline constexpr std::uint8_t kMavStateBoot = 1;
inline constexpr std::uint8_t kMavStateActive = 4;
inline constexpr std::uint8_t kMavStateCritical = 5;
// MAV_SYS_STATUS_SENSOR bits
inline constexpr std::uint32_t kSensor3dGyro = 1u << 0;
inline constexpr std::uint32_t kSensor3dAccel = 1u << 1;
inline constexpr std::uint32_t kSensor3dMag = 1u << 2;
// HIGHRES_IMU fields_updated (HIGHRES_IMU_UPDATED_FLAGS)
inline constexpr std::uint16_t kImuXacc = 1u << 0, kImuYacc = 1u << 1, kImuZacc = 1u << 2;
inline constexpr std::uint16_t kImuXgyro = 1u << 3, kImuYgyro = 1u << 4, kImuZgyro = 1u << 5;
inline constexpr std::uint16_t kImuTemperature = 1u << 12;

// HEARTBEAT (#0)
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGeneric;
  std::uint8_t autopilot = kMavAutopilotInvalid;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateActive;
  std::uint8_t mavlink_version = 3;
};

// SYS_STATUS (#1); the *_extended extension fields are sent as zero.
struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  static constexpr std::uint8_t kCrcExtra = 124;
  std::uint32_t sensors_present = 0;  // MAV_SYS_STATUS_SENSOR bits
  std::uint32_t sensors_enabled = 0;
  std::uint32_t sensors_health = 0;               // bit set: healthy
  std::uint16_t load = 0;                         // main loop busy, 0..1000 (per mille)
  std::uint16_t voltage_battery_mv = UINT16_MAX;  // UINT16_MAX: not sent
  std::int16_t current_battery_ca = -1;           // -1: not sent
  std::uint16_t drop_rate_comm = 0;               // per 10 000
  std::uint16_t errors_comm = 0;
  std::array<std::uint16_t, 4> errors_count{};
  std::int8_t battery_remaining_pct = -1;  // -1: not sent
};

// ATTITUDE (#30)
struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  std::uint32_t time_boot_ms = 0;
  float roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  float rollspeed_rad_s = 0, pitchspeed_rad_s = 0, yawspeed_rad_s = 0;
};

// ATTITUDE_QUATERNION (#31); extension repr_offset_q sent as zero (no offset).
struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  static constexpr std::uint8_t kCrcExtra = 246;
  std::uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1, 0, 0, 0};  // w, x, y, z (q1..q4)
  float rollspeed_rad_s = 0, pitchspeed_rad_s = 0, yawspeed_rad_s = 0;
};

// HIGHRES_IMU (#105); with the extension field id (IMU instance, 0 = first).
struct HighresImu {
  static constexpr std::uint32_t kId = 105;
  static constexpr std::uint8_t kCrcExtra = 93;
  std::uint64_t time_usec = 0;
  std::array<float, 3> acc_m_s2{};
  std::array<float, 3> gyro_rad_s{};
  std::array<float, 3> mag_gauss{};
  float abs_pressure_hpa = 0, diff_pressure_hpa = 0, pressure_alt = 0;
  float temperature_c = 0;
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;
};

// VIBRATION (#241): vibration levels, m/s^2, and clipping counts per accelerometer
// (clipping_0 the first; we have one).
struct Vibration {
  static constexpr std::uint32_t kId = 241;
  static constexpr std::uint8_t kCrcExtra = 90;
  std::uint64_t time_usec = 0;
  std::array<float, 3> vibration_m_s2{};
  std::array<std::uint32_t, 3> clipping{};
};

// Payload in wire order, full length (before truncation); returns its length.
std::size_t pack(const Heartbeat& m, std::uint8_t* payload);
std::size_t pack(const SysStatus& m, std::uint8_t* payload);
std::size_t pack(const Attitude& m, std::uint8_t* payload);
std::size_t pack(const AttitudeQuaternion& m, std::uint8_t* payload);
std::size_t pack(const HighresImu& m, std::uint8_t* payload);
std::size_t pack(const Vibration& m, std::uint8_t* payload);

// One message as a complete frame in out (kMaxFrameBytes); returns the frame size.
template <class M>
std::size_t encode(const M& m, std::uint8_t seq, Endpoint from, std::uint8_t* out) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = pack(m, payload.data());
  return encode_frame(M::kId, M::kCrcExtra, payload.data(), n, seq, from, out);
}

}  // namespace att::io::mavlink
