// SPDX-License-Identifier: MIT
#pragma once
// Decimation of a timestamped sample stream to a target rate (socket watch/raw, CAN
// per-message rates). Pure: the time is the sample's own timestamp, so tests drive it
// with a synthetic time base and batches drained from the ring decimate correctly.
#include <cstdint>
#include <span>

namespace att::io {

struct RateGate {
  double period_s = 0.0;       // 1 / rate; <= 0 passes every sample
  bool enabled = false;        // false: nothing passes
  bool started = false;        // false until the first sample passed
  double next_due_s = 0.0;     // timestamp from which the next sample passes, s
  std::uint64_t last_seq = 0;  // seq of the last passed sample (never passes twice)
};

// rate_hz > 0: that rate; rate_hz <= 0 or not finite: every sample. Restarts the schedule.
RateGate make_rate_gate(double rate_hz);
inline RateGate rate_gate_off() { return RateGate{}; }

// True when the sample (seq, t_s) should be sent. `dt_s` is the sample period of the
// stream: a sample within dt/2 of the due time passes, so a 50 Hz gate on a 200 Hz
// loop with timestamp jitter still takes every fourth sample. The schedule advances by
// whole periods (the mean rate is exact); after a gap of more than one period it
// restarts at the sample instead of bursting to catch up.
bool rate_gate_pass(RateGate* gate, std::uint64_t seq, double t_s, double dt_s);

// Sample timestamp from which the gate passes its next sample, before the dt/2 slack:
// -inf when it would pass the very next one (not started, or every sample), +inf when
// it is off. The I/O thread sleeps until the first sink falls due.
double rate_gate_next_due_s(const RateGate& gate);
// The earliest of several gates' (an output with one gate per message).
double rate_gates_next_due_s(std::span<const RateGate> gates);

}  // namespace att::io
