// SPDX-License-Identifier: MIT
#include "mavlink_sender.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "attitude/rotation.hpp"
#include "attitude/units.hpp"
#include "flag_names.hpp"
#include "ifname.hpp"
#include "json_encode.hpp"
#include "toml_reader.hpp"

namespace att::io {
namespace {

constexpr std::uint32_t kImuSensors = mavlink::kSensor3dGyro | mavlink::kSensor3dAccel;

// Sockaddr of a numeric target, "a.b.c.d:port" or "[v6-address]:port" with an optional
// scope on the v6 address ("[fe80::1%eth0]:port", a link-local address needs one); false
// with *error on anything else. The port is 1..65535 in decimal digits alone (no sign,
// no space). resolve_scope: turn the scope's interface name into its index now (an
// interface that does not exist yet is no error in the config, only when opening).
bool to_sockaddr(const std::string& target, sockaddr_storage* ss, socklen_t* len,
                 std::string* error, bool resolve_scope) {
  std::string host;
  std::string port;
  const bool bracketed = !target.empty() && target.front() == '[';
  if (bracketed) {
    const auto close = target.find(']');
    if (close == std::string::npos || close + 1 >= target.size() || target[close + 1] != ':') {
      *error = "expected \"[v6-address]:port\"";
      return false;
    }
    host = target.substr(1, close - 1);
    port = target.substr(close + 2);
  } else {
    const auto colon = target.rfind(':');
    if (colon == std::string::npos || target.find(':') != colon) {
      *error = "expected \"a.b.c.d:port\" or \"[v6-address]:port\"";
      return false;
    }
    host = target.substr(0, colon);
    port = target.substr(colon + 1);
  }
  const bool digits = !port.empty() && port.size() <= 5 &&
                      port.find_first_not_of("0123456789") == std::string::npos;
  const long p = digits ? std::strtol(port.c_str(), nullptr, 10) : 0;
  if (p < 1 || p > 65535) {
    *error = "port '" + port + "' is not 1..65535 (decimal digits only)";
    return false;
  }
  std::memset(ss, 0, sizeof *ss);
  auto* v4 = reinterpret_cast<sockaddr_in*>(ss);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(ss);
  if (!bracketed) {
    if (inet_pton(AF_INET, host.c_str(), &v4->sin_addr) != 1) {
      *error = "host '" + host + "' is not a numeric IPv4 address (no DNS lookups; IPv6 goes " +
               "in brackets)";
      return false;
    }
    v4->sin_family = AF_INET;
    v4->sin_port = htons(static_cast<std::uint16_t>(p));
    *len = sizeof *v4;
    return true;
  }
  const auto percent = host.find('%');
  const std::string address = host.substr(0, percent);
  if (inet_pton(AF_INET6, address.c_str(), &v6->sin6_addr) != 1) {
    *error = "host '" + address + "' is not a numeric IPv6 address (an IPv4 one goes without " +
             "brackets; no DNS lookups)";
    return false;
  }
  if (percent != std::string::npos) {
    const std::string scope = host.substr(percent + 1);
    if (const std::string why = interface_name_error(scope); !why.empty()) {
      *error = "scope '" + scope + "': " + why;
      return false;
    }
    if (resolve_scope) {
      v6->sin6_scope_id = if_nametoindex(scope.c_str());
      if (v6->sin6_scope_id == 0) {
        *error = "scope '" + scope + "': " + errno_text(errno);
        return false;
      }
    }
  } else if (IN6_IS_ADDR_LINKLOCAL(&v6->sin6_addr)) {
    *error = "link-local address '" + address + "' needs its interface: \"[" + address +
             "%eth0]:" + port + "\"";
    return false;
  }
  v6->sin6_family = AF_INET6;
  v6->sin6_port = htons(static_cast<std::uint16_t>(p));
  *len = sizeof *v6;
  return true;
}

class LinuxUdpSocketOps final : public UdpSocketOps {
 public:
  int open(const std::string& target) override {
    sockaddr_storage ss{};
    socklen_t len = 0;
    std::string error;
    errno = 0;  // if_nametoindex's ENODEV: the scope's interface is not there (yet)
    if (!to_sockaddr(target, &ss, &len, &error, true)) return errno == ENODEV ? -ENODEV : -EINVAL;
    const int fd = ::socket(ss.ss_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) return -errno;
    // A broadcast target (255.255.255.255 or a subnet's, as ground stations listen on)
    // needs SO_BROADCAST, else connect() fails with EACCES; it permits nothing else.
    const int on = 1;
    if (ss.ss_family == AF_INET &&
        ::setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &on, sizeof on) != 0) {
      const int err = errno;
      ::close(fd);
      return -err;
    }
    // Connected: the kernel reports ICMP port unreachable as ECONNREFUSED on a later send.
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&ss), len) != 0) {
      const int err = errno;
      ::close(fd);
      return -err;
    }
    return fd;
  }
  int send(int fd, const std::uint8_t* data, std::size_t n) override {
    return ::send(fd, data, n, MSG_DONTWAIT | MSG_NOSIGNAL) >= 0 ? 0 : errno;
  }
  void close(int fd) override { ::close(fd); }
};

float rad(double deg) { return static_cast<float>(deg * kRadPerDeg); }

std::uint32_t time_boot_ms(double t_s) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(t_s * 1e3)));
}

}  // namespace

bool parse_udp_target(const std::string& target, std::string* error) {
  sockaddr_storage ss{};
  socklen_t len = 0;
  return to_sockaddr(target, &ss, &len, error, false);
}

UdpSocketOps& linux_udp_socket_ops() {
  static LinuxUdpSocketOps ops;
  return ops;
}

MavlinkSender::MavlinkSender(const MavlinkSenderParams& params, LogFn log, UdpSocketOps* ops)
    : params_(params),
      log_(std::move(log)),
      ops_(ops ? ops : &linux_udp_socket_ops()),
      reopen_(params.retry_interval_s) {
  const double rates_hz[kGateCount] = {params.attitude_rate_hz, params.attitude_quaternion_rate_hz,
                                       params.highres_imu_rate_hz, params.vibration_rate_hz};
  for (std::size_t i = 0; i < kGateCount; ++i)
    gates_[i] = rates_hz[i] > 0.0 ? make_rate_gate(rates_hz[i]) : rate_gate_off();
  heartbeat_period_s_ = params.heartbeat_rate_hz > 0.0 ? 1.0 / params.heartbeat_rate_hz : 0.0;
  sys_status_period_s_ = params.sys_status_rate_hz > 0.0 ? 1.0 / params.sys_status_rate_hz : 0.0;
}

MavlinkSender::~MavlinkSender() { shutdown(); }

void MavlinkSender::shutdown() {
  if (fd_ >= 0) ops_->close(fd_);
  fd_ = -1;
  stopped_ = true;
}

nlohmann::json MavlinkSender::stats_json() const {
  nlohmann::json j = counters_json<MavlinkSenderCounters>(counters_, kMavlinkSenderCounterFields);
  j["target"] = params_.target;
  j["state"] = fd_ >= 0 ? "up" : "down";
  j["last_error"] = counters_.last_errno == 0 ? std::string() : errno_text(counters_.last_errno);
  return j;
}

void MavlinkSender::poll(double now_s) {
  if (stopped_) return;
  if (fd_ < 0 && reopen_.due(now_s)) {
    const int fd = ops_->open(params_.target);
    if (fd >= 0) {
      fd_ = fd;
      if (reopen_.opened() && log_) log_("mavlink: socket to " + params_.target + " open");
    } else {
      ++counters_.open_failures;
      counters_.last_errno = -fd;
      if (reopen_.failed() && log_) {
        char retry[48];
        std::snprintf(retry, sizeof retry, "; retrying every %g s", params_.retry_interval_s);
        log_("mavlink: socket to " + params_.target + ": " + errno_text(-fd) + retry);
      }
    }
  }
  if (heartbeat_period_s_ > 0.0 && now_s >= next_heartbeat_s_) {
    next_heartbeat_s_ = now_s + heartbeat_period_s_;
    send_heartbeat(now_s);
  }
  if (sys_status_period_s_ > 0.0 && now_s >= next_sys_status_s_) {
    next_sys_status_s_ = now_s + sys_status_period_s_;
    send_sys_status(now_s);
  }
}

bool MavlinkSender::stale(double now_s) const {
  return !have_sample_ || now_s - last_sample_t_s_ > params_.stale_after_s;
}

template <class M>
void MavlinkSender::send(const M& m) {
  if (fd_ < 0) {
    ++counters_.dropped_down;
    return;
  }
  std::uint8_t frame[mavlink::kMaxFrameBytes];
  const std::size_t n =
      mavlink::encode(m, seq_, mavlink::Endpoint{params_.system_id, params_.component_id}, frame);
  const int err = ops_->send(fd_, frame, n);
  if (err == 0) {
    ++counters_.datagrams_sent;
    ++seq_;  // wraps at 256
    return;
  }
  counters_.last_errno = err;
  if (err == ECONNREFUSED)
    ++counters_.refused;
  else if (err == EHOSTUNREACH || err == ENETUNREACH)
    ++counters_.unreachable;
  else if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS)
    ++counters_.dropped_busy;
  else
    ++counters_.dropped_error;
}

void MavlinkSender::send_heartbeat(double now_s) {
  mavlink::Heartbeat hb;
  // Saturated: the attitude integrates a clipped rate or tilts to a clipped accel, so
  // the estimate is not to be trusted while it lasts (common.xml MAV_STATE_CRITICAL:
  // failsafe, still navigating).
  if (last_flags_ & (kFlagSensorFault | kFlagStuckData | kFlagSaturated))
    hb.system_status = mavlink::kMavStateCritical;  // also a chip absent at start-up
  else if (stale(now_s))
    hb.system_status = have_sample_ ? mavlink::kMavStateCritical : mavlink::kMavStateBoot;
  else if (last_flags_ & kFlagInitializing)
    hb.system_status = mavlink::kMavStateBoot;
  else
    hb.system_status = mavlink::kMavStateActive;
  send(hb);
}

void MavlinkSender::send_sys_status(double now_s) {
  mavlink::SysStatus st;
  // Gyro and accel are present and enabled; the magnetometer when one is configured, so
  // receivers know whether heading can be referenced, and its health whether it is.
  const std::uint32_t sensors = kImuSensors | (params_.magnetometer ? mavlink::kSensor3dMag : 0u);
  st.sensors_present = sensors;
  st.sensors_enabled = sensors;
  // kFlagSaturated says an axis of the gyro or the accel is at full scale, not which
  // sensor: both health bits clear while it is set (common.xml: a cleared bit is unhealthy).
  const bool healthy =
      !stale(now_s) && !(last_flags_ & (kFlagSensorFault | kFlagStuckData | kFlagSaturated));
  const bool mag_healthy =
      params_.magnetometer &&
      !(last_flags_ & (kFlagMagFault | kFlagMagDisturbed | kFlagYawUnreferenced));
  st.sensors_health = healthy ? (kImuSensors | (mag_healthy ? mavlink::kSensor3dMag : 0u)) : 0u;
  send(st);
}

void MavlinkSender::on_sample(const AttitudeSnapshot& snap) {
  last_flags_ = snap.flags;  // HEARTBEAT CRITICAL, SYS_STATUS unhealthy while sensor_fault
  // A stale tick has no new attitude: MAVLink's messages have no validity bit, so none
  // is sent and HEARTBEAT / SYS_STATUS (on_poll) say why.
  if (snap.flags & kFlagStale) return;
  have_sample_ = true;
  last_sample_t_s_ = snap.t_s;
  const float p = rad(snap.rate_dps[0]), q = rad(snap.rate_dps[1]), r = rad(snap.rate_dps[2]);
  if (rate_gate_pass(&gates_[kAttitude], snap.seq, snap.t_s, snap.dt_s)) {
    mavlink::Attitude m;
    m.time_boot_ms = time_boot_ms(snap.t_s);
    // Straight from the quaternion in radians, MAVLink's unit: no detour through degrees.
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    euler_zyx_rad(to_quaternion(snap.q_nb), &roll, &pitch, &yaw);
    m.roll_rad = static_cast<float>(roll);
    m.pitch_rad = static_cast<float>(pitch);
    m.yaw_rad = static_cast<float>(yaw);
    m.rollspeed_rad_s = p;
    m.pitchspeed_rad_s = q;
    m.yawspeed_rad_s = r;
    send(m);
  }
  if (rate_gate_pass(&gates_[kQuaternion], snap.seq, snap.t_s, snap.dt_s)) {
    mavlink::AttitudeQuaternion m;
    m.time_boot_ms = time_boot_ms(snap.t_s);
    for (std::size_t i = 0; i < 4; ++i) m.q[i] = static_cast<float>(snap.q_nb[i]);
    m.rollspeed_rad_s = p;
    m.pitchspeed_rad_s = q;
    m.yawspeed_rad_s = r;
    send(m);
  }
  if (rate_gate_pass(&gates_[kImu], snap.seq, snap.t_s, snap.dt_s)) {
    mavlink::HighresImu m;
    m.time_usec = static_cast<std::uint64_t>(std::llround(snap.t_s * 1e6));
    for (std::size_t i = 0; i < 3; ++i) {
      m.acc_m_s2[i] = static_cast<float>(snap.accel_g[i] * kStandardGravity);
      m.gyro_rad_s[i] = rad(snap.rate_dps[i]);
    }
    m.temperature_c = static_cast<float>(snap.temp_c);
    m.fields_updated = mavlink::kImuXacc | mavlink::kImuYacc | mavlink::kImuZacc |
                       mavlink::kImuXgyro | mavlink::kImuYgyro | mavlink::kImuZgyro |
                       mavlink::kImuTemperature;
    send(m);
  }
  if (rate_gate_pass(&gates_[kVibration], snap.seq, snap.t_s, snap.dt_s)) {
    // The accel's vibration per chip axis (RMS is sign-blind: an axis-aligned mounting
    // only permutes them); clipping_0: our one accelerometer's clipped samples, all axes.
    mavlink::Vibration m;
    m.time_usec = static_cast<std::uint64_t>(std::llround(snap.t_s * 1e6));
    for (std::size_t i = 0; i < 3; ++i) {
      m.vibration_m_s2[i] = static_cast<float>(snap.vib_accel_g[i] * kStandardGravity);
      m.clipping[0] += snap.clip_accel[i];
    }
    send(m);
  }
}

double MavlinkSender::next_output_due_s() const { return rate_gates_next_due_s(gates_); }

MavlinkSenderParams parse_mavlink_section(TomlSection& s) {
  MavlinkSenderParams m;
  std::string why;
  if (s.get_string("target", &m.target) && !parse_udp_target(m.target, &why))
    s.error(s.node("target"), "target", why);
  get_int_as(s, "system_id", 1, 255, &m.system_id);
  get_int_as(s, "component_id", 1, 255, &m.component_id);
  s.get_double("heartbeat_rate_hz", 0, 10, &m.heartbeat_rate_hz);
  s.get_double("sys_status_rate_hz", 0, 10, &m.sys_status_rate_hz);
  s.get_double("attitude_rate_hz", 0, 1000, &m.attitude_rate_hz);
  s.get_double("attitude_quaternion_rate_hz", 0, 1000, &m.attitude_quaternion_rate_hz);
  s.get_double("highres_imu_rate_hz", 0, 1000, &m.highres_imu_rate_hz);
  s.get_double("vibration_rate_hz", 0, 1000, &m.vibration_rate_hz);
  return m;
}

std::unique_ptr<Output> make_mavlink_sender(const MavlinkSenderParams& params, const OutputEnv& env,
                                            std::string*) {
  if (env.info)
    env.info("mavlink: MAVLink 2 to " + params.target + " as system " +
             std::to_string(params.system_id) + " component " +
             std::to_string(params.component_id));
  MavlinkSenderParams with_mag = params;
  with_mag.magnetometer = env.magnetometer;  // SYS_STATUS: 3D mag present and its health
  return std::make_unique<MavlinkSender>(with_mag, env.log);
}

}  // namespace att::io
