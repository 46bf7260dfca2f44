#pragma once
// Status flag bits carried in every attitude output (socket "flags", CAN Status).
// The bit numbers are part of the wire protocol: proto/attituded.dbc and
// proto/socket-protocol.md document them. Never renumber; only append.
#include <cstdint>
#include <string_view>

namespace att {

enum Flag : std::uint32_t {
  kFlagAccelRejected = 1u << 0,    // accel correction skipped: | |a| - 1 g | above threshold
  kFlagYawUnreferenced = 1u << 1,  // yaw is gyro-only (no magnetometer): it drifts
  kFlagTempClamped = 1u << 2,      // chip temperature outside the tempcal range, clamped
  kFlagNoTempcal = 1u << 3,        // no tempcal loaded: gyro drift not compensated
  kFlagTempcalInvalid = 1u << 4,   // a tempcal file was configured but could not be loaded
  kFlagSampleRejected = 1u << 5,   // the last sample was rejected (non-finite, bad dt)
  kFlagAtRest = 1u << 6,           // rest detected: residual gyro bias is being estimated
  kFlagInitializing = 1u << 7,     // filter has not yet had its first valid sample
  kFlagSensorFault = 1u << 8,      // N consecutive sensor read failures, re-initialising
  kFlagStuckData = 1u << 9,        // identical raw data for M consecutive reads
  kFlagSaturated = 1u << 10,       // an axis at full scale in the last sample
};

struct FlagName {
  std::uint32_t bit;
  std::string_view name;
};

// Names as used on the socket protocol, in bit order.
inline constexpr FlagName kFlagNames[] = {
    {kFlagAccelRejected, "accel_rejected"},
    {kFlagYawUnreferenced, "yaw_unreferenced"},
    {kFlagTempClamped, "temp_clamped"},
    {kFlagNoTempcal, "no_tempcal"},
    {kFlagTempcalInvalid, "tempcal_invalid"},
    {kFlagSampleRejected, "sample_rejected"},
    {kFlagAtRest, "at_rest"},
    {kFlagInitializing, "initializing"},
    {kFlagSensorFault, "sensor_fault"},
    {kFlagStuckData, "stuck_data"},
    {kFlagSaturated, "saturated"},
};

}  // namespace att
