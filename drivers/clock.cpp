// SPDX-License-Identifier: MIT
#include "clock.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>

namespace att {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double MonotonicClock::now_s() { return monotonic_s(); }

void MonotonicClock::sleep_s(double duration_s) {
  if (!(duration_s > 0.0)) return;
  double whole = std::floor(duration_s);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(whole);
  ts.tv_nsec = static_cast<long>((duration_s - whole) * 1e9);
  // Relative sleep, resumed with the remainder when a signal interrupts it.
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

}  // namespace att
