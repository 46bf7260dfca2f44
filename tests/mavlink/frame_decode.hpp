// SPDX-License-Identifier: MIT
#pragma once
// A MAVLink 2 frame decoder for the C++ tests, written from the serialization rules
// (mavlink.io "Packet Serialization") and common.xml, not from our encoder: the magic,
// the header, the 24-bit msgid, the X.25 CRC over header, payload and CRC_EXTRA, and the
// payload's trailing zeros restored. So the C++ tests check frames even where the npm
// decoder cannot be installed.
#include <cstdint>
#include <optional>
#include <vector>

namespace att::test::mavlink {

struct Frame {
  std::uint8_t seq = 0, sysid = 0, compid = 0;
  std::uint32_t msgid = 0;
  std::vector<std::uint8_t> payload;  // zero-extended to the message's full length

  std::uint32_t u32(std::size_t at) const {
    return static_cast<std::uint32_t>(payload.at(at)) |
           static_cast<std::uint32_t>(payload.at(at + 1)) << 8 |
           static_cast<std::uint32_t>(payload.at(at + 2)) << 16 |
           static_cast<std::uint32_t>(payload.at(at + 3)) << 24;
  }
  std::uint8_t u8(std::size_t at) const { return payload.at(at); }
};

// common.xml: CRC_EXTRA and the full payload length (base fields, no extensions).
struct MessageInfo {
  std::uint32_t msgid;
  std::uint8_t crc_extra;
  std::size_t length;
};
inline constexpr MessageInfo kMessages[] = {
    {0, 50, 9},     // HEARTBEAT
    {1, 124, 31},   // SYS_STATUS
    {30, 39, 28},   // ATTITUDE
    {31, 246, 32},  // ATTITUDE_QUATERNION
    {105, 93, 62},  // HIGHRES_IMU
};

// CRC-16/MCRF4XX, bit by bit (poly 0x1021 reflected = 0x8408, init 0xFFFF).
inline std::uint16_t crc16_mcrf4xx(const std::uint8_t* d, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= d[i];
    for (int b = 0; b < 8; ++b)
      crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408)
                      : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

// The frame, or nothing when it is not a valid unsigned MAVLink 2 frame of a known message.
inline std::optional<Frame> decode(const std::vector<std::uint8_t>& f) {
  if (f.size() < 12 || f[0] != 0xFD || f[2] != 0) return std::nullopt;  // magic, no flags
  const std::size_t len = f[1];
  if (f.size() != 10 + len + 2) return std::nullopt;
  Frame out;
  out.seq = f[4];
  out.sysid = f[5];
  out.compid = f[6];
  out.msgid = f[7] | static_cast<std::uint32_t>(f[8]) << 8 | static_cast<std::uint32_t>(f[9]) << 16;
  const MessageInfo* info = nullptr;
  for (const MessageInfo& m : kMessages)
    if (m.msgid == out.msgid) info = &m;
  if (!info || len > info->length) return std::nullopt;
  std::uint16_t crc = crc16_mcrf4xx(f.data() + 1, 9 + len, 0xFFFF);
  crc = crc16_mcrf4xx(&info->crc_extra, 1, crc);
  if ((f[10 + len] | f[11 + len] << 8) != crc) return std::nullopt;
  out.payload.assign(f.begin() + 10, f.begin() + 10 + static_cast<std::ptrdiff_t>(len));
  out.payload.resize(info->length, 0);
  return out;
}

}  // namespace att::test::mavlink
