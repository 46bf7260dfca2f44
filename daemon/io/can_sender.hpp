// SPDX-License-Identifier: MIT
#pragma once
// SocketCAN sender for the I/O thread: a non-blocking CAN_RAW socket bound to one
// interface, per-message rates, and faults that are counted, never fatal:
//
//   interface missing / down / no CAN in the kernel at start -> state down, one warning,
//       a reopen attempt every retry_interval_s (driven by poll(now_s)); frames that
//       fall due meanwhile are dropped and counted in dropped_down.
//   ENOBUFS / EAGAIN mid-run (tx queue full) -> frame dropped, dropped_enobufs; stays up.
//   ENETDOWN / ENODEV / ENXIO mid-run -> dropped_down, socket closed, state down, retried.
//   any other send error -> dropped_error, last_errno; stays up.
//
// Nothing blocks, nothing throws. Counters are never reset by the library.
//
// Driving it (I/O thread), as an io::Output:
//                            sender.on_poll(now_s);            // every loop iteration
//                            sender.on_sample(snapshot);       // every snapshot, in order
// The per-message rates gate on the snapshot's own timestamp (RateGate), so feeding a
// batch drained from the ring sends the same frames as feeding them one by one.
#include <linux/can.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "can_frames.hpp"
#include "counter_table.hpp"
#include "output.hpp"
#include "rate_gate.hpp"
#include "reopen_timer.hpp"
#include "snapshot.hpp"

namespace att::io {

// [can] in attituded.toml (the config parser reads straight into it), but for
// retry_interval_s. The defaults here are the documented ones.
struct CanSenderParams {
  std::string interface = "can0";
  std::uint32_t base_id = kDefaultCanBaseId;  // standard 11-bit, messages at base_id + 0..3
  double attitude_rate_hz = 100.0;            // Hz, 0 = off
  double rates_rate_hz = 100.0;               // Hz, 0 = off
  double accel_temp_rate_hz = 100.0;          // Hz, 0 = off
  double quaternion_rate_hz = 0.0;            // Hz, 0 = off (the default)
  double retry_interval_s = 1.0;              // s between reopen attempts while down
};

enum class CanLinkState { down, up };

struct CanSenderCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t dropped_enobufs = 0;  // tx queue full (ENOBUFS, EAGAIN)
  std::uint64_t dropped_down = 0;     // due while down, or ENETDOWN/ENODEV/ENXIO on send
  std::uint64_t dropped_error = 0;    // any other send error
  std::uint64_t reopen_attempts = 0;  // open attempts, the first one included
  std::uint64_t open_failures = 0;
  std::uint64_t went_down = 0;  // up -> down transitions after a successful open
  int last_errno = 0;           // of the last failure (open or send), 0 = none yet
};

// STATS "can" keys of the counters (last_errno goes out as the text "last_error").
inline constexpr CounterField<CanSenderCounters> kCanSenderCounterFields[] = {
    {"frames_sent", &CanSenderCounters::frames_sent},
    {"dropped_enobufs", &CanSenderCounters::dropped_enobufs},
    {"dropped_down", &CanSenderCounters::dropped_down},
    {"dropped_error", &CanSenderCounters::dropped_error},
    {"reopen_attempts", &CanSenderCounters::reopen_attempts},
    {"open_failures", &CanSenderCounters::open_failures},
    {"went_down", &CanSenderCounters::went_down},
};

// Socket calls, injected so tests can play faults (libcanard-style vtable).
class CanSocketOps {
 public:
  virtual ~CanSocketOps() = default;
  // Non-blocking CAN_RAW socket bound to `ifname`, interface up. fd >= 0, or -errno.
  virtual int open(const std::string& ifname) = 0;
  // 0 when the frame was queued, else the errno.
  virtual int send(int fd, const can_frame& frame) = 0;
  virtual void close(int fd) = 0;
};

// The real thing: if_nametoindex, socket(PF_CAN, SOCK_RAW, CAN_RAW), SIOCGIFFLAGS
// (IFF_UP), no receive filter (we only transmit), bind.
CanSocketOps& linux_can_socket_ops();

class CanSender final : public Output {
 public:
  // `ops` defaults to linux_can_socket_ops() and must outlive the sender. Opens
  // nothing until the first poll(). A base_id beyond 0x7FC is logged (IDs get masked);
  // the config parser should reject it first.
  explicit CanSender(const CanSenderParams& params, LogFn log = {}, CanSocketOps* ops = nullptr);
  ~CanSender() override;
  CanSender(const CanSender&) = delete;
  CanSender& operator=(const CanSender&) = delete;

  // Output: "can".
  std::string_view name() const override { return "can"; }
  // Opens / reopens the socket when down and due (every I/O loop iteration).
  void on_poll(double now_s) override { poll(now_s); }
  void poll(double now_s);
  // Sends the messages that are due for this snapshot. The rolling counter of a
  // message advances per frame sent (DBC: "+1 per frame sent"), so a receiver sees no
  // false gap while the link is down; drops are counted here instead.
  void on_sample(const AttitudeSnapshot& snap) override;
  // Sample time from which the next frame falls due (rate_gate_next_due_s of the
  // earliest message), s.
  double next_output_due_s() const override;
  // STATS "can": interface, state, every counter, last_error.
  nlohmann::json stats_json() const override;
  // Closes the socket; nothing is sent after it.
  void shutdown() override;
  // Sends one frame now; false when it was dropped (counted).
  bool send(const can_frame& frame);

  CanLinkState state() const { return fd_ >= 0 ? CanLinkState::up : CanLinkState::down; }
  const CanSenderCounters& counters() const { return counters_; }
  const CanSenderParams& params() const { return params_; }
  // Monotonic time of the next reopen attempt while down (for an epoll timeout), s.
  double next_retry_s() const { return reopen_.next_retry_s(); }

 private:
  void try_open();
  void go_down(int err);

  CanSenderParams params_;
  LogFn log_;
  CanSocketOps* ops_;
  int fd_ = -1;
  double last_now_s_ = 0.0;
  ReopenTimer reopen_;  // stopped by shutdown(): never reopened
  RateGate gates_[kCanMessageCount];
  std::uint8_t counters_rolling_[kCanMessageCount] = {};
  CanSenderCounters counters_;
};

// [can] in the output registry: its keys (interface, base_id, the four *_rate_hz) and
// the sender built from them (it opens at its first poll).
CanSenderParams parse_can_section(TomlSection& section);
std::unique_ptr<Output> make_can_sender(const CanSenderParams& params, const OutputEnv& env,
                                        std::string* error);
inline constexpr OutputEntry kCanOutput = {
    "can", true, [](TomlSection& s) { return std::any(parse_can_section(s)); },
    [](const SectionConfigs& c, const OutputEnv& env, std::string* error) {
      return make_can_sender(c.get<CanSenderParams>("can"), env, error);
    }};

}  // namespace att::io
