// SPDX-License-Identifier: MIT
#pragma once
// NMEA 2000 payloads, pure (no sockets, no clock): what the NMEA 2000 output
// (nmea2000_sender.hpp) puts in each frame. Field layouts from canboat's PGN database
// (analyzer/pgn.h); proto/nmea2000.md gives every byte.
//
//   encode_attitude          PGN 127257 Attitude: SID, yaw, pitch, roll
//   encode_rate_of_turn      PGN 127251 Rate of Turn: SID, rate
//   encode_vessel_heading    PGN 127250 Vessel Heading: SID, heading, deviation, variation,
//   reference encode_heartbeat         PGN 126993 Heartbeat product_information      PGN 126996
//   Product Information, 134 bytes fast_packet              a payload over 8 bytes as NMEA 2000
//   fast-packet frames
//
// Fields are little-endian. A value we do not know (NaN) is sent as the field's "data
// not available" code (all ones but the sign bit for a signed field: 0x7FFF, 0x7FFFFFFF;
// all ones for an unsigned one); a value outside the field's range as its "out of range"
// code (0x7FFE, 0xFFFE ...), reported through out_of_range.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace att::io::n2k {

inline constexpr std::uint32_t kPgnHeartbeat = 126993;
inline constexpr std::uint32_t kPgnProductInformation = 126996;
inline constexpr std::uint32_t kPgnVesselHeading = 127250;
inline constexpr std::uint32_t kPgnRateOfTurn = 127251;
inline constexpr std::uint32_t kPgnAttitude = 127257;
// Default priorities (canboat's database).
inline constexpr std::uint8_t kPriorityHeading = 2;  // 127250, 127251
inline constexpr std::uint8_t kPriorityAttitude = 3;
inline constexpr std::uint8_t kPriorityProductInformation = 6;
inline constexpr std::uint8_t kPriorityHeartbeat = 7;
// NAME fields of an NMEA 2000 attitude sensor: device class 60 Navigation, function
// 140 "Ownship Attitude", industry group 4 Marine.
inline constexpr std::uint8_t kDeviceClassNavigation = 60;
inline constexpr std::uint8_t kFunctionAttitude = 140;
inline constexpr std::uint8_t kIndustryGroupMarine = 4;

using Payload = std::array<std::uint8_t, 8>;

struct Encoded {
  Payload data{};
  bool out_of_range = false;  // some field carries its out-of-range code
};

// Angles in rad (NaN: not available), 1e-4 rad/bit, int16.
Encoded encode_attitude(std::uint8_t sid, double yaw_rad, double pitch_rad, double roll_rad);
// rad/s (NaN: not available), 3.125e-8 rad/s per bit (1/32 of 1e-6), int32.
Encoded encode_rate_of_turn(std::uint8_t sid, double rate_rad_s);

enum class HeadingReference : std::uint8_t { true_north = 0, magnetic = 1 };
// Heading in [0, 2 pi) rad (uint16), deviation and variation (int16), 1e-4 rad/bit.
Encoded encode_vessel_heading(std::uint8_t sid, double heading_rad, double deviation_rad,
                              double variation_rad, HeadingReference reference);

// The interval at which we send it, ms (60000 is the standard's); the sequence counter
// (0..252, wrapping); equipment status operational or fault. Both controller states
// "error active" (we see no bus errors through a J1939 socket).
Payload encode_heartbeat(std::uint16_t interval_ms, std::uint8_t counter, bool fault);

struct ProductInformation {
  std::uint16_t nmea2000_version = 2100;  // 0.001/bit: 2.100
  std::uint16_t product_code = 0;
  std::string model_id = "attituded";  // fixed 32-byte strings, padded with 0xFF
  std::string software_version = "0.1.0";
  std::string model_version = "MPU-6050";
  std::string serial_code = "0";
  std::uint8_t certification_level = 0;  // 0 = Level A
  std::uint8_t load_equivalency = 0;     // 50 mA units; 0: not powered from the bus
};
inline constexpr std::size_t kProductInformationBytes = 134;
std::array<std::uint8_t, kProductInformationBytes> product_information(const ProductInformation& p);

// Fast-packet frames of a payload of n <= 223 bytes (the first frame: sequence << 5 | 0,
// the length, 6 bytes; each next one: sequence << 5 | index, 7 bytes; the last padded
// with 0xFF). Returns the number of frames written to out (up to max_frames), 0 when n
// does not fit.
std::size_t fast_packet(const std::uint8_t* data, std::size_t n, std::uint8_t sequence,
                        Payload* out, std::size_t max_frames);

}  // namespace att::io::n2k
