// SPDX-License-Identifier: MIT
#include "j1939_sender.hpp"

#include <linux/can.h>
#include <linux/can/j1939.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "drivers/clock.hpp"
#include "flag_names.hpp"
#include "json_encode.hpp"
#include "toml_reader.hpp"

namespace att::io {
namespace {

using j1939::AddressClaimer;
constexpr int kMaxFramesPerPoll = 64;  // bounds one poll's work on a flooded bus

class LinuxJ1939SocketOps final : public J1939SocketOps {
 public:
  int open(const std::string& ifname, std::uint64_t name, std::uint8_t address) override {
    // The socket first: a kernel without J1939 says so (EAFNOSUPPORT, EPROTONOSUPPORT)
    // whether or not the interface exists.
    const int fd = ::socket(PF_CAN, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_J1939);
    if (fd < 0) return -errno;
    const unsigned ifindex = if_nametoindex(ifname.c_str());
    if (ifindex == 0) {
      ::close(fd);
      return -ENODEV;
    }
    const int on = 1;
    // Only the network-management PGNs come in: Address Claimed and Request.
    j1939_filter filters[2] = {};
    filters[0].pgn = J1939_PGN_ADDRESS_CLAIMED;
    filters[1].pgn = J1939_PGN_REQUEST;
    for (j1939_filter& f : filters) f.pgn_mask = J1939_PGN_PDU1_MAX;
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(ifindex);
    addr.can_addr.j1939.name = name;
    addr.can_addr.j1939.addr = address;
    addr.can_addr.j1939.pgn = J1939_NO_PGN;
    if (::setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &on, sizeof on) != 0 ||
        ::setsockopt(fd, SOL_CAN_J1939, SO_J1939_FILTER, filters, sizeof filters) != 0 ||
        ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int err = errno;
      ::close(fd);
      return -err;
    }
    return fd;
  }
  int send(int fd, std::uint32_t pgn, std::uint8_t priority, const std::uint8_t* data,
           std::size_t n) override {
    const int prio = priority;
    if (::setsockopt(fd, SOL_CAN_J1939, SO_J1939_SEND_PRIO, &prio, sizeof prio) != 0) return errno;
    sockaddr_can to{};
    to.can_family = AF_CAN;  // ifindex 0: the bound interface
    to.can_addr.j1939.name = J1939_NO_NAME;
    to.can_addr.j1939.addr = J1939_NO_ADDR;  // broadcast
    to.can_addr.j1939.pgn = pgn;
    const ssize_t sent = ::sendto(fd, data, n, MSG_DONTWAIT | MSG_NOSIGNAL,
                                  reinterpret_cast<const sockaddr*>(&to), sizeof to);
    return sent >= 0 ? 0 : errno;
  }
  int receive(int fd, J1939Received* out) override {
    sockaddr_can from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd, out->data, sizeof out->data, MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -errno;
    out->len = static_cast<std::uint8_t>(n);
    out->pgn = from.can_addr.j1939.pgn;
    out->sa = from.can_addr.j1939.addr;
    return 1;
  }
  void close(int fd) override { ::close(fd); }
};

// An open's errno and what to do about it: the missing kernel module or interface named.
std::string open_error_text(int err, const std::string& ifname) {
  std::string text = errno_text(err);
  if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
    text += ": the kernel has no CAN J1939 support loaded; modprobe can-j1939";
  else if (err == ENODEV)
    text += ": no interface " + ifname;
  return text;
}

bool is_link_down_errno(int err) { return err == ENETDOWN || err == ENODEV || err == ENXIO; }

// A PDU1 PGN's low byte is its destination: compare without it.
bool is_pgn(std::uint32_t pgn, std::uint32_t pdu1_pgn) {
  return (pgn & J1939_PGN_PDU1_MAX) == pdu1_pgn;
}

std::string hex_name(std::uint64_t name) {
  char text[20];
  std::snprintf(text, sizeof text, "%016" PRIX64, name);
  return text;
}

const char* state_text(AddressClaimer::State s, bool up) {
  if (!up) return "down";
  switch (s) {
    case AddressClaimer::State::claimed: return "claimed";
    case AddressClaimer::State::cannot_claim: return "cannot_claim";
    case AddressClaimer::State::idle:
    case AddressClaimer::State::claiming: break;
  }
  return "claiming";
}

}  // namespace

J1939SocketOps& linux_j1939_socket_ops() {
  static LinuxJ1939SocketOps ops;
  return ops;
}

J1939Sender::J1939Sender(const J1939SenderParams& params, LogFn log, J1939SocketOps* ops,
                         std::function<double()> clock)
    : params_(params),
      log_(std::move(log)),
      ops_(ops != nullptr ? ops : &linux_j1939_socket_ops()),
      clock_(clock ? std::move(clock) : std::function<double()>(monotonic_s)),
      reopen_(params.retry_interval_s),
      claimer_(j1939::pack_name(params.name), params.address) {
  const double rates_hz[kGateCount] = {params.ssi2_rate_hz, params.angular_rate_rate_hz,
                                       params.acceleration_rate_hz};
  for (int i = 0; i < kGateCount; ++i)
    gates_[i] = rates_hz[i] > 0.0 ? make_rate_gate(rates_hz[i]) : rate_gate_off();
}

J1939Sender::~J1939Sender() { shutdown(); }

void J1939Sender::shutdown() {
  if (fd_ >= 0) ops_->close(fd_);
  fd_ = -1;
  reopen_.stop();
}

void J1939Sender::log(const std::string& text) const {
  if (log_) log_("j1939: " + params_.interface + ": " + text);
}

void J1939Sender::on_poll(double now_s) {
  now_s_ = now_s;
  if (fd_ < 0 && reopen_.due(now_s)) open_socket(now_s);
  if (fd_ >= 0) receive_all(now_s);
  if (claimer_.poll(now_s)) {
    char text[48];
    std::snprintf(text, sizeof text, "claimed address %u (0x%02X)", claimer_.address(),
                  claimer_.address());
    log(text);
  }
}

void J1939Sender::open_socket(double now_s) {
  const bool lost = claimer_.state() == AddressClaimer::State::cannot_claim;
  const std::uint8_t address = lost ? j1939::kNullAddress : claimer_.address();
  const int fd = ops_->open(params_.interface, claimer_.name(), address);
  if (fd < 0) {
    ++counters_.open_failures;
    counters_.last_errno = -fd;
    if (reopen_.failed()) {
      char text[64];
      std::snprintf(text, sizeof text, "; retrying every %g s", reopen_.retry_interval_s());
      log("no J1939 socket on " + params_.interface + " (" +
          open_error_text(-fd, params_.interface) + ")" + text);
    }
    return;
  }
  fd_ = fd;
  bound_address_ = address;
  if (reopen_.opened()) log("J1939 socket open");
  if (!lost) act(claimer_.start(now_s));  // claim (again) on every open
}

void J1939Sender::receive_all(double now_s) {
  for (int i = 0; i < kMaxFramesPerPoll && fd_ >= 0; ++i) {
    J1939Received f;
    const int r = ops_->receive(fd_, &f);
    if (r < 0) count_socket_error(-r);
    if (r <= 0) return;
    if (is_pgn(f.pgn, j1939::kPgnAddressClaimed) && f.len == 8) {
      const std::uint64_t name = j1939::name_from_payload(f.data);
      const std::uint8_t before = claimer_.address();
      const auto state_before = claimer_.state();
      const auto action = claimer_.on_claim(f.sa, name, now_s);
      const bool contended = f.sa == before && name != claimer_.name() &&
                             state_before != AddressClaimer::State::cannot_claim;
      if (contended && action == AddressClaimer::Action::claim && claimer_.address() == before) {
        ++counters_.claims_defended;
      } else if (contended && action != AddressClaimer::Action::none) {
        ++counters_.addresses_lost;
        char text[96];
        std::snprintf(
            text, sizeof text, "address %u lost to NAME %s; %s", before, hex_name(name).c_str(),
            action == AddressClaimer::Action::cannot_claim ? "no address left, not sending"
                                                           : "claiming another");
        log(text);
      }
      act(action);
    } else if (is_pgn(f.pgn, j1939::kPgnRequest) && f.len >= 3 &&
               (f.data[0] | f.data[1] << 8 | f.data[2] << 16) == j1939::kPgnAddressClaimed) {
      const auto action = claimer_.on_request();
      if (action != AddressClaimer::Action::none) ++counters_.requests_answered;
      act(action);
    }
  }
}

void J1939Sender::act(AddressClaimer::Action action) {
  switch (action) {
    case AddressClaimer::Action::none: return;
    case AddressClaimer::Action::claim:
      if (rebind(claimer_.address())) send_claim();
      return;
    case AddressClaimer::Action::cannot_claim:
      if (rebind(j1939::kNullAddress)) send_claim();
      return;
  }
}

// The kernel takes the source address from the socket's binding: a new address is a
// new socket bound to it.
bool J1939Sender::rebind(std::uint8_t address) {
  if (fd_ >= 0 && address == bound_address_) return true;
  if (fd_ >= 0) ops_->close(fd_);
  fd_ = -1;
  const int fd = ops_->open(params_.interface, claimer_.name(), address);
  if (fd < 0) {
    ++counters_.open_failures;
    counters_.last_errno = -fd;
    reopen_.went_down(now_s_);
    log("cannot bind address " + std::to_string(address) + " (" +
        open_error_text(-fd, params_.interface) + ")");
    return false;
  }
  fd_ = fd;
  bound_address_ = address;
  return true;
}

void J1939Sender::send_claim() {
  const j1939::Payload p = j1939::name_payload(claimer_.name());
  const int err =
      ops_->send(fd_, j1939::kPgnAddressClaimed, j1939::kClaimPriority, p.data(), p.size());
  if (err == 0)
    ++counters_.claims_sent;
  else
    count_socket_error(err);
}

void J1939Sender::count_socket_error(int err) {
  counters_.last_errno = err;
  if (err == EADDRNOTAVAIL) {
    ++counters_.dropped_unclaimed;
  } else if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) {
    ++counters_.dropped_busy;
  } else if (is_link_down_errno(err)) {
    ++counters_.dropped_down;
    ops_->close(fd_);
    fd_ = -1;
    reopen_.went_down(now_s_);
    log("went down (" + errno_text(err) + ")");
  } else {
    ++counters_.dropped_error;
  }
}

void J1939Sender::send_pgn(std::uint32_t pgn, const j1939::EncodeResult& r) {
  if (r.out_of_range) ++counters_.out_of_range;
  const int err = ops_->send(fd_, pgn, j1939::kDataPriority, r.data.data(), r.data.size());
  if (err == 0)
    ++counters_.frames_sent;
  else
    count_socket_error(err);
}

void J1939Sender::on_sample(const AttitudeSnapshot& snap) {
  bool due[kGateCount];
  bool any = false;
  for (int i = 0; i < kGateCount; ++i) {
    due[i] = rate_gate_pass(&gates_[i], snap.seq, snap.t_s, snap.dt_s);
    any = any || due[i];
  }
  if (!any) return;
  const bool fault = (snap.flags & (kFlagSensorFault | kFlagStuckData)) != 0;
  const double latency_ms = (clock_() - snap.t_s) * 1e3;
  for (int i = 0; i < kGateCount; ++i) {
    if (!due[i]) continue;
    if (fd_ < 0) {
      ++counters_.dropped_down;
      continue;
    }
    if (!claimer_.can_send()) {
      ++counters_.dropped_unclaimed;
      continue;
    }
    using j1939::FigureOfMerit;
    const FigureOfMerit sensor_merit = fault                           ? FigureOfMerit::error
                                       : (snap.flags & kFlagSaturated) ? FigureOfMerit::degraded
                                                                       : FigureOfMerit::functional;
    if (i == kSsi2) {
      const EulerDeg e = euler_deg(snap);
      j1939::Ssi2 m;
      m.pitch_deg = e.pitch_deg;
      m.roll_deg = e.roll_deg;
      m.compensation = fault ? j1939::Compensation::error : j1939::Compensation::on;
      m.merit = fault ? FigureOfMerit::error
                : (snap.flags & (kFlagAccelRejected | kFlagInitializing))
                    ? FigureOfMerit::degraded
                    : FigureOfMerit::functional;
      m.latency_ms = latency_ms;
      send_pgn(j1939::kPgnSsi2, j1939::encode_ssi2(m));
    } else if (i == kAngularRate) {
      j1939::AngularRate m;  // FRD body rates: p about x (roll), q about y (pitch), r about z
      m.pitch_dps = snap.rate_dps[1];
      m.roll_dps = snap.rate_dps[0];
      m.yaw_dps = snap.rate_dps[2];
      m.merit = sensor_merit;
      m.latency_ms = latency_ms;
      send_pgn(j1939::kPgnAngularRate, j1939::encode_angular_rate(m));
    } else {
      j1939::Acceleration m;  // specific force along y (right), x (forward), z (down)
      m.lateral_m_s2 = snap.accel_g[1] * kStandardGravity;
      m.longitudinal_m_s2 = snap.accel_g[0] * kStandardGravity;
      m.vertical_m_s2 = snap.accel_g[2] * kStandardGravity;
      m.merit = sensor_merit;
      m.latency_ms = latency_ms;
      send_pgn(j1939::kPgnAcceleration, j1939::encode_acceleration(m));
    }
  }
}

double J1939Sender::next_output_due_s() const {
  double due = HUGE_VAL;
  for (const RateGate& g : gates_) due = std::fmin(due, rate_gate_next_due_s(g));
  return due;
}

nlohmann::json J1939Sender::stats_json() const {
  nlohmann::json j = counters_json<J1939SenderCounters>(counters_, kJ1939SenderCounterFields);
  j["interface"] = params_.interface;
  j["state"] = state_text(claimer_.state(), fd_ >= 0);
  j["address"] = claimer_.state() == AddressClaimer::State::cannot_claim
                     ? static_cast<int>(j1939::kNullAddress)
                     : static_cast<int>(claimer_.address());
  j["name"] = hex_name(claimer_.name());
  j["last_error"] = counters_.last_errno == 0 ? std::string() : errno_text(counters_.last_errno);
  return j;
}

namespace {

// [j1939.name]: the NAME's fields, each within its width (J1939-81).
void read_j1939_name(TomlSection s, j1939::NameFields* n) {
  get_int_as(s, "identity_number", 0, (1 << 21) - 1, &n->identity_number);
  get_int_as(s, "manufacturer_code", 0, (1 << 11) - 1, &n->manufacturer_code);
  get_int_as(s, "ecu_instance", 0, 7, &n->ecu_instance);
  get_int_as(s, "function_instance", 0, 31, &n->function_instance);
  get_int_as(s, "function", 0, 255, &n->function);
  get_int_as(s, "vehicle_system", 0, 127, &n->vehicle_system);
  get_int_as(s, "vehicle_system_instance", 0, 15, &n->vehicle_system_instance);
  get_int_as(s, "industry_group", 0, 7, &n->industry_group);
  s.get_bool("arbitrary_address_capable", &n->arbitrary_address_capable);
  s.finish();
}

}  // namespace

J1939SenderParams parse_j1939_section(TomlSection& s) {
  J1939SenderParams j;
  read_interface(s, &j.interface);
  // 254 is the null address and 255 the global one: neither can be claimed.
  get_int_as(s, "address", 0, 253, &j.address);
  read_j1939_name(s.sub("name"), &j.name);
  s.get_double("ssi2_rate_hz", 0, 1000, &j.ssi2_rate_hz);
  s.get_double("angular_rate_rate_hz", 0, 1000, &j.angular_rate_rate_hz);
  s.get_double("acceleration_rate_hz", 0, 1000, &j.acceleration_rate_hz);
  return j;
}

std::unique_ptr<Output> make_j1939_sender(const J1939SenderParams& params, const OutputEnv& env,
                                          std::string*) {
  if (env.info) {
    char line[128];
    std::snprintf(line, sizeof line, "j1939: on %s, preferred address %u, NAME %016llX",
                  params.interface.c_str(), params.address,
                  static_cast<unsigned long long>(j1939::pack_name(params.name)));
    env.info(line);
  }
  return std::make_unique<J1939Sender>(params, env.log);
}

}  // namespace att::io
