// SPDX-License-Identifier: MIT
#pragma once
// A loop stalled inside one sensor transfer (a bus that hangs) publishes nothing, not
// even its stale ticks: the last snapshot would pass for fresh and the streams would go
// quiet. The I/O side sees the loop's heartbeat stop and, after stall_after_s, stands in
// for the missing ticks: the last snapshot, flagged stale, at the loop's period, with
// `age` growing and `seq` +1 per period. Its seq numbers are taken from the loop's
// future ones, so every later loop snapshot is delivered with seq + seq_offset().
#include <cmath>
#include <cstdint>

#include "drivers/sensor_flags.hpp"
#include "snapshot.hpp"

namespace att::io {

class LoopStallCover {
 public:
  // No heartbeat for this long: stalled. Above a loaded machine's scheduling delays of
  // a SCHED_OTHER loop, below MAVLink's stale_after_s (0.5 s).
  static constexpr double kStallAfter_s = 0.25;

  explicit LoopStallCover(double period_s) : period_s_(period_s) {}

  // Every I/O wake-up. beat: Heartbeat::count(); latest: the loop's newest snapshot
  // (Handoff::latest, seq as the loop numbered it), seq 0 = none yet. True with *out
  // when a stand-in tick is due; call again until false.
  bool due(std::uint64_t beat, double now_s, const AttitudeSnapshot& latest,
           AttitudeSnapshot* out) {
    if (beat != last_beat_ || latest.seq == 0) {
      last_beat_ = beat;
      last_beat_s_ = now_s;
      stalled_ = false;
      return false;
    }
    if (!stalled_) {
      if (now_s - last_beat_s_ < kStallAfter_s) return false;
      stalled_ = true;
      next_s_ = now_s;
    }
    if (now_s < next_s_) return false;
    // Ticks that fell due while the I/O thread slept go out as one (the latest); seq
    // counts the periods skipped, as the loop's late wake-ups do.
    while (next_s_ + period_s_ <= now_s) {
      next_s_ += period_s_;
      ++offset_;
    }
    *out = latest;
    out->seq = latest.seq + ++offset_;
    const double last_valid_s = latest.t_s - latest.age_s;  // a stale one has age > 0
    out->t_s = next_s_;
    out->wall_ns =
        latest.wall_ns + static_cast<std::int64_t>(std::llround((next_s_ - latest.t_s) * 1e9));
    out->age_s = next_s_ - last_valid_s;
    out->dt_s = 0.0;
    out->flags |= kFlagStale;
    next_s_ += period_s_;
    return true;
  }
  // Added to the seq of every loop snapshot delivered from now on.
  std::uint64_t seq_offset() const { return offset_; }
  bool stalled() const { return stalled_; }
  // When the next stand-in tick falls due (CLOCK_MONOTONIC, s); +inf while the loop beats.
  double next_due_s() const { return stalled_ ? next_s_ : last_beat_s_ + kStallAfter_s; }

 private:
  double period_s_;
  std::uint64_t last_beat_ = 0;
  double last_beat_s_ = 0.0;
  bool stalled_ = false;
  double next_s_ = 0.0;
  std::uint64_t offset_ = 0;
};

}  // namespace att::io
