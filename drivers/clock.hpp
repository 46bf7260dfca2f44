// SPDX-License-Identifier: MIT
#pragma once
// Injected time: a monotonic clock and a sleeper. The driver and the simulator take a
// Clock& so tests run on a fake clock and never sleep for real.
#include <cstdint>

namespace att {

// CLOCK_MONOTONIC in integer ns (schedules kept in ns never drift).
std::int64_t monotonic_ns();
// CLOCK_MONOTONIC, s: the time of the samples' stamps (MonotonicClock) and of the I/O side.
double monotonic_s();

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic time, s (CLOCK_MONOTONIC in production).
  virtual double now_s() = 0;
  // Block the calling thread for duration_s (s); <= 0 returns at once.
  virtual void sleep_s(double duration_s) = 0;
};

// CLOCK_MONOTONIC and clock_nanosleep.
class MonotonicClock final : public Clock {
 public:
  double now_s() override;
  void sleep_s(double duration_s) override;
};

// Fake clock for tests and replays: time moves only by sleep_s() and advance().
class ManualClock final : public Clock {
 public:
  explicit ManualClock(double start_s = 0.0) : t_s_(start_s) {}
  double now_s() override { return t_s_; }
  void sleep_s(double duration_s) override {
    if (duration_s > 0.0) {
      t_s_ += duration_s;
      slept_s_ += duration_s;
    }
  }
  void advance(double dt_s) { t_s_ += dt_s; }
  void set(double t_s) { t_s_ = t_s; }
  double slept_s() const { return slept_s_; }  // total time asked of sleep_s, s

 private:
  double t_s_;
  double slept_s_ = 0.0;
};

}  // namespace att
