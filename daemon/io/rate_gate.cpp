// SPDX-License-Identifier: MIT
#include "rate_gate.hpp"

#include <cmath>

namespace att::io {

RateGate make_rate_gate(double rate_hz) {
  RateGate g;
  g.enabled = true;
  g.period_s = (std::isfinite(rate_hz) && rate_hz > 0.0) ? 1.0 / rate_hz : 0.0;
  return g;
}

bool rate_gate_pass(RateGate* gate, std::uint64_t seq, double t_s, double dt_s) {
  if (!gate->enabled) return false;
  if (gate->started && seq == gate->last_seq) return false;
  const double slack_s = (std::isfinite(dt_s) && dt_s > 0.0) ? 0.5 * dt_s : 0.0;
  if (gate->started && t_s + slack_s < gate->next_due_s) return false;

  if (!gate->started || t_s - gate->next_due_s > gate->period_s) {
    gate->next_due_s = t_s + gate->period_s;  // first sample, or after a gap: restart
  } else {
    gate->next_due_s += gate->period_s;
  }
  gate->started = true;
  gate->last_seq = seq;
  return true;
}

double rate_gate_next_due_s(const RateGate& gate) {
  if (!gate.enabled) return HUGE_VAL;
  if (!gate.started || gate.period_s <= 0.0) return -HUGE_VAL;
  return gate.next_due_s;
}

double rate_gates_next_due_s(std::span<const RateGate> gates) {
  double due = HUGE_VAL;
  for (const RateGate& g : gates) due = std::fmin(due, rate_gate_next_due_s(g));
  return due;
}

}  // namespace att::io
