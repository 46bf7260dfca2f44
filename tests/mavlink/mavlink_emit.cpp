// SPDX-License-Identifier: MIT
// Test driver: reads one JSON object per line on stdin, {"msg": NAME, "seq": n,
// "sysid": n, "compid": n, "fields": {...}} with the field names of common.xml, and
// writes each as a MAVLink 2 frame (att::io::mavlink::encode) to stdout. The decoding
// and the checks are done by an independent implementation (tests/mavlink/decode.js).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "mavlink_codec.hpp"

namespace mav = att::io::mavlink;
using nlohmann::json;

namespace {

template <class T>
T get(const json& f, const char* key, T fallback) {
  return f.contains(key) ? f.at(key).get<T>() : fallback;
}

std::size_t encode_one(const json& j, std::uint8_t* out) {
  const std::string msg = j.at("msg").get<std::string>();
  const auto seq = j.at("seq").get<std::uint8_t>();
  const mav::Endpoint from{j.at("sysid").get<std::uint8_t>(), j.at("compid").get<std::uint8_t>()};
  const json& f = j.at("fields");
  if (msg == "HEARTBEAT") {
    mav::Heartbeat m;
    m.custom_mode = get<std::uint32_t>(f, "custom_mode", 0);
    m.type = get<std::uint8_t>(f, "type", m.type);
    m.autopilot = get<std::uint8_t>(f, "autopilot", m.autopilot);
    m.base_mode = get<std::uint8_t>(f, "base_mode", 0);
    m.system_status = get<std::uint8_t>(f, "system_status", m.system_status);
    return mav::encode(m, seq, from, out);
  }
  if (msg == "SYS_STATUS") {
    mav::SysStatus m;
    m.sensors_present = get<std::uint32_t>(f, "onboard_control_sensors_present", 0);
    m.sensors_enabled = get<std::uint32_t>(f, "onboard_control_sensors_enabled", 0);
    m.sensors_health = get<std::uint32_t>(f, "onboard_control_sensors_health", 0);
    m.load = get<std::uint16_t>(f, "load", 0);
    m.errors_count[0] = get<std::uint16_t>(f, "errors_count1", 0);
    return mav::encode(m, seq, from, out);
  }
  if (msg == "ATTITUDE") {
    mav::Attitude m;
    m.time_boot_ms = get<std::uint32_t>(f, "time_boot_ms", 0);
    m.roll_rad = get<float>(f, "roll", 0);
    m.pitch_rad = get<float>(f, "pitch", 0);
    m.yaw_rad = get<float>(f, "yaw", 0);
    m.rollspeed_rad_s = get<float>(f, "rollspeed", 0);
    m.pitchspeed_rad_s = get<float>(f, "pitchspeed", 0);
    m.yawspeed_rad_s = get<float>(f, "yawspeed", 0);
    return mav::encode(m, seq, from, out);
  }
  if (msg == "ATTITUDE_QUATERNION") {
    mav::AttitudeQuaternion m;
    m.time_boot_ms = get<std::uint32_t>(f, "time_boot_ms", 0);
    m.q = {get<float>(f, "q1", 1), get<float>(f, "q2", 0), get<float>(f, "q3", 0),
           get<float>(f, "q4", 0)};
    m.rollspeed_rad_s = get<float>(f, "rollspeed", 0);
    m.pitchspeed_rad_s = get<float>(f, "pitchspeed", 0);
    m.yawspeed_rad_s = get<float>(f, "yawspeed", 0);
    return mav::encode(m, seq, from, out);
  }
  if (msg == "HIGHRES_IMU") {
    mav::HighresImu m;
    m.time_usec = get<std::uint64_t>(f, "time_usec", 0);
    m.acc_m_s2 = {get<float>(f, "xacc", 0), get<float>(f, "yacc", 0), get<float>(f, "zacc", 0)};
    m.gyro_rad_s = {get<float>(f, "xgyro", 0), get<float>(f, "ygyro", 0),
                    get<float>(f, "zgyro", 0)};
    m.temperature_c = get<float>(f, "temperature", 0);
    m.fields_updated = get<std::uint16_t>(f, "fields_updated", 0);
    m.id = get<std::uint8_t>(f, "id", 0);
    return mav::encode(m, seq, from, out);
  }
  if (msg == "VIBRATION") {
    mav::Vibration m;
    m.time_usec = get<std::uint64_t>(f, "time_usec", 0);
    m.vibration_m_s2 = {get<float>(f, "vibration_x", 0), get<float>(f, "vibration_y", 0),
                        get<float>(f, "vibration_z", 0)};
    m.clipping = {get<std::uint32_t>(f, "clipping_0", 0), get<std::uint32_t>(f, "clipping_1", 0),
                  get<std::uint32_t>(f, "clipping_2", 0)};
    return mav::encode(m, seq, from, out);
  }
  return 0;
}

}  // namespace

int main() {
  std::string line;
  int lineno = 0;
  while (std::getline(std::cin, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::uint8_t frame[mav::kMaxFrameBytes];
    std::size_t n = 0;
    try {
      n = encode_one(json::parse(line), frame);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mavlink_emit: line %d: %s\n", lineno, e.what());
      return 2;
    }
    if (n == 0) {
      std::fprintf(stderr, "mavlink_emit: line %d: unknown message\n", lineno);
      return 2;
    }
    std::fwrite(frame, 1, n, stdout);
  }
  return 0;
}
