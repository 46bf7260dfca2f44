// SPDX-License-Identifier: MIT
#include "can_sender.hpp"

#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "json_encode.hpp"
#include "toml_reader.hpp"

namespace att::io {
namespace {

class LinuxCanSocketOps final : public CanSocketOps {
 public:
  int open(const std::string& ifname) override {
    if (ifname.empty() || ifname.size() >= IFNAMSIZ) return -EINVAL;
    const unsigned index = if_nametoindex(ifname.c_str());
    if (index == 0) return -errno;
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) return -errno;
    const int err = setup(fd, ifname, index);
    if (err != 0) {
      ::close(fd);
      return -err;
    }
    return fd;
  }

  int send(int fd, const can_frame& frame) override {
    const ssize_t n = ::send(fd, &frame, sizeof frame, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0) return errno;
    return n == static_cast<ssize_t>(sizeof frame) ? 0 : EIO;
  }

  void close(int fd) override { ::close(fd); }

 private:
  // 0 or errno.
  static int setup(int fd, const std::string& ifname, unsigned index) {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size());
    if (::ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) return errno;
    if ((ifr.ifr_flags & IFF_UP) == 0) return ENETDOWN;
    // Transmit only: an empty filter list receives nothing, so no rx queue fills up.
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) < 0) return errno;
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) return errno;
    return 0;
  }
};

bool is_link_down_errno(int err) { return err == ENETDOWN || err == ENODEV || err == ENXIO; }

std::string down_message(const std::string& ifname, std::string_view what, int err,
                         double retry_s) {
  char retry[32];
  std::snprintf(retry, sizeof retry, "%g", retry_s);
  return "can: " + ifname + " " + std::string(what) + " (" + errno_text(err) +
         "), retrying every " + retry + " s";
}

}  // namespace

CanSocketOps& linux_can_socket_ops() {
  static LinuxCanSocketOps ops;
  return ops;
}

CanSender::CanSender(const CanSenderParams& params, LogFn log, CanSocketOps* ops)
    : params_(params),
      log_(std::move(log)),
      ops_(ops != nullptr ? ops : &linux_can_socket_ops()),
      reopen_(params.retry_interval_s) {
  const double rates_hz[kCanMessageCount] = {params.attitude_rate_hz, params.rates_rate_hz,
                                             params.accel_temp_rate_hz, params.quaternion_rate_hz};
  for (int i = 0; i < kCanMessageCount; ++i) {
    gates_[i] = rates_hz[i] > 0.0 ? make_rate_gate(rates_hz[i]) : rate_gate_off();
  }
  if (!can_base_id_valid(params_.base_id) && log_) {
    char text[96];
    std::snprintf(text, sizeof text,
                  "can: base_id 0x%X + 3 exceeds 11 bits; IDs are masked to 0x7FF",
                  params_.base_id);
    log_(text);
  }
}

CanSender::~CanSender() { shutdown(); }

void CanSender::shutdown() {
  if (fd_ >= 0) ops_->close(fd_);
  fd_ = -1;
  reopen_.stop();
}

void CanSender::poll(double now_s) {
  last_now_s_ = now_s;
  if (fd_ < 0 && reopen_.due(now_s)) try_open();
}

void CanSender::try_open() {
  ++counters_.reopen_attempts;
  const int fd = ops_->open(params_.interface);
  if (fd >= 0) {
    fd_ = fd;
    reopen_.opened();
    if (log_) log_("can: " + params_.interface + " up");
    return;
  }
  ++counters_.open_failures;
  counters_.last_errno = -fd;
  if (reopen_.failed() && log_) {
    log_(down_message(params_.interface, "down", -fd, params_.retry_interval_s));
  }
}

void CanSender::go_down(int err) {
  ops_->close(fd_);
  fd_ = -1;
  ++counters_.went_down;
  reopen_.went_down(last_now_s_);
  if (log_) {
    log_(down_message(params_.interface, "went down", err, params_.retry_interval_s));
  }
}

bool CanSender::send(const can_frame& frame) {
  if (fd_ < 0) {
    ++counters_.dropped_down;
    return false;
  }
  const int err = ops_->send(fd_, frame);
  if (err == 0) {
    ++counters_.frames_sent;
    return true;
  }
  counters_.last_errno = err;
  if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) {
    ++counters_.dropped_enobufs;
  } else if (is_link_down_errno(err)) {
    ++counters_.dropped_down;
    go_down(err);
  } else {
    ++counters_.dropped_error;
  }
  return false;
}

void CanSender::on_sample(const AttitudeSnapshot& snap) {
  for (int i = 0; i < kCanMessageCount; ++i) {
    if (!rate_gate_pass(&gates_[i], snap.seq, snap.t_s, snap.dt_s)) continue;
    const auto msg = static_cast<CanMessage>(i);
    // The DBC's Counter is "+1 per frame sent": a frame dropped while the link is down
    // or the queue is full does not advance it, so a receiver sees no false gap.
    if (!send(encode_message(msg, snap, counters_rolling_[i], params_.base_id))) continue;
    counters_rolling_[i] = static_cast<std::uint8_t>((counters_rolling_[i] + 1u) & kCanCounterMask);
  }
}

double CanSender::next_output_due_s() const { return rate_gates_next_due_s(gates_); }

nlohmann::json CanSender::stats_json() const {
  nlohmann::json j = counters_json<CanSenderCounters>(counters_, kCanSenderCounterFields);
  j["interface"] = params_.interface;
  j["state"] = state() == CanLinkState::up ? "up" : "down";
  j["last_error"] = counters_.last_errno == 0 ? std::string() : errno_text(counters_.last_errno);
  return j;
}

CanSenderParams parse_can_section(TomlSection& s) {
  CanSenderParams c;
  read_interface(s, &c.interface);
  // Four messages from base_id: the last must stay within 11 bits.
  get_int_as(s, "base_id", 0, 0x7FF - (kCanMessageCount - 1), &c.base_id);
  s.get_double("attitude_rate_hz", 0, 1000, &c.attitude_rate_hz);
  s.get_double("rates_rate_hz", 0, 1000, &c.rates_rate_hz);
  s.get_double("accel_temp_rate_hz", 0, 1000, &c.accel_temp_rate_hz);
  s.get_double("quaternion_rate_hz", 0, 1000, &c.quaternion_rate_hz);
  return c;
}

std::unique_ptr<Output> make_can_sender(const CanSenderParams& params, const OutputEnv& env,
                                        std::string*) {
  return std::make_unique<CanSender>(params, env.log);
}

}  // namespace att::io
