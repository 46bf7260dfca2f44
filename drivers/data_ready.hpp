// SPDX-License-Identifier: MIT
#pragma once
// The chip's data-ready interrupt as the real-time loop sees it: edges on the GPIO line
// wired to the chip's INT pin, each with the kernel's timestamp. With one configured
// (sensor.drdy_gpio), the loop waits on the edge instead of only sleeping
// (daemon/attituded/rt_loop.hpp); tests inject the edges.
//
// GpiodEdges (open_gpiod_edges): one line of a gpiochip through libgpiod v1 (Debian 12:
// 1.6), rising edges: the MPU-6050's INT is active high, push-pull, a 50 us pulse with
// INT_PIN_CFG = 0. The kernel stamps line events with CLOCK_MONOTONIC from Linux 5.7 on;
// an older kernel's CLOCK_REALTIME stamp (more than a second off the monotonic clock)
// is replaced by the time the edge was read, and counted.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace att {

// sensor.drdy_gpio = "gpiochip0:17": a chip as the gpiod tools name it (gpiochip0,
// /dev/gpiochip0, or its number) and the line's offset on it.
struct GpioLine {
  std::string chip;  // empty: no data-ready line
  unsigned offset = 0;
  bool empty() const { return chip.empty(); }
  std::string describe() const;  // "gpiochip0:17"
};

// "chip:offset" into *out; false with *error saying what is wrong (the caller names the key).
bool parse_gpio_line(std::string_view text, GpioLine* out, std::string* error);

enum class EdgeWait : std::uint8_t {
  edge,     // *edge_ns: the newest edge's kernel stamp
  timeout,  // no edge by the deadline
  error,    // the line failed; *err_no: errno
};

class DataReadyEdges {
 public:
  virtual ~DataReadyEdges() = default;
  // Blocks until a rising edge stamped at or after not_before_ns, or until deadline_ns
  // (both CLOCK_MONOTONIC, ns). Queued edges older than not_before_ns are discarded.
  // Real-time loop: no allocation, no blocking but the wait itself.
  virtual EdgeWait wait(std::int64_t not_before_ns, std::int64_t deadline_ns, std::int64_t* edge_ns,
                        int* err_no) = 0;
  // Edge stamps that were not CLOCK_MONOTONIC (replaced by the read time).
  virtual std::uint64_t restamped() const { return 0; }
  virtual std::string describe() const = 0;  // "gpiochip0:17"
};

// The line requested for rising edges as "attituded", or null with *error naming the
// line and the errno (no such chip, line busy, permission).
std::unique_ptr<DataReadyEdges> open_gpiod_edges(const GpioLine& line, std::string* error);

}  // namespace att
