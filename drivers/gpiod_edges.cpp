// SPDX-License-Identifier: MIT
#include <gpiod.h>
#include <time.h>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>

#include "clock.hpp"
#include "data_ready.hpp"

namespace att {
namespace {

std::int64_t to_ns(const timespec& ts) {
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class GpiodEdges final : public DataReadyEdges {
 public:
  GpiodEdges(gpiod_chip* chip, gpiod_line* line, GpioLine where)
      : chip_(chip), line_(line), where_(std::move(where)) {}
  ~GpiodEdges() override {
    gpiod_line_release(line_);
    gpiod_chip_close(chip_);
  }
  GpiodEdges(const GpiodEdges&) = delete;
  GpiodEdges& operator=(const GpiodEdges&) = delete;

  EdgeWait wait(std::int64_t not_before_ns, std::int64_t deadline_ns, std::int64_t* edge_ns,
                int* err_no) override {
    for (;;) {
      const std::int64_t now_ns = monotonic_ns();
      const std::int64_t left_ns = deadline_ns > now_ns ? deadline_ns - now_ns : 0;
      const timespec timeout{static_cast<time_t>(left_ns / 1'000'000'000),
                             static_cast<long>(left_ns % 1'000'000'000)};
      const int rc = gpiod_line_event_wait(line_, &timeout);
      if (rc < 0) {
        *err_no = errno;
        return EdgeWait::error;
      }
      if (rc == 0) return EdgeWait::timeout;
      gpiod_line_event events[16];  // the kernel queues 16 per line (v1 uAPI)
      const int n = gpiod_line_event_read_multiple(line_, events, 16);
      if (n < 0) {
        *err_no = errno;
        return EdgeWait::error;
      }
      const std::int64_t read_ns = monotonic_ns();
      bool found = false;
      for (int i = 0; i < n; ++i) {
        if (events[i].event_type != GPIOD_LINE_EVENT_RISING_EDGE) continue;
        std::int64_t t_ns = to_ns(events[i].ts);
        if (std::llabs(read_ns - t_ns) > 1'000'000'000) {  // a CLOCK_REALTIME stamp (< 5.7)
          t_ns = read_ns;
          ++restamped_;
        }
        if (t_ns >= not_before_ns) {
          *edge_ns = t_ns;
          found = true;
        }
      }
      if (found) return EdgeWait::edge;
      if (left_ns == 0) return EdgeWait::timeout;
    }
  }
  std::uint64_t restamped() const override { return restamped_; }
  std::string describe() const override { return where_.describe(); }

 private:
  gpiod_chip* chip_;
  gpiod_line* line_;
  GpioLine where_;
  std::uint64_t restamped_ = 0;
};

}  // namespace

std::string GpioLine::describe() const { return chip + ":" + std::to_string(offset); }

bool parse_gpio_line(std::string_view text, GpioLine* out, std::string* error) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    *error = "expected \"chip:line\", e.g. \"gpiochip0:17\"";
    return false;
  }
  const std::string_view num = text.substr(colon + 1);
  unsigned offset = 0;
  const auto [end, ec] = std::from_chars(num.data(), num.data() + num.size(), offset);
  if (ec != std::errc{} || end != num.data() + num.size() || offset > 1023) {
    *error = "the line after ':' must be an offset 0..1023, got \"" + std::string(num) + "\"";
    return false;
  }
  out->chip = std::string(text.substr(0, colon));
  out->offset = offset;
  return true;
}

std::unique_ptr<DataReadyEdges> open_gpiod_edges(const GpioLine& line, std::string* error) {
  gpiod_chip* chip = gpiod_chip_open_lookup(line.chip.c_str());
  if (chip == nullptr) {
    *error = "cannot open GPIO chip \"" + line.chip + "\": " + std::strerror(errno);
    return nullptr;
  }
  gpiod_line* l = gpiod_chip_get_line(chip, line.offset);
  if (l == nullptr) {
    *error = "GPIO chip \"" + line.chip + "\" has no line " + std::to_string(line.offset) + ": " +
             std::strerror(errno);
    gpiod_chip_close(chip);
    return nullptr;
  }
  if (gpiod_line_request_rising_edge_events(l, "attituded") != 0) {
    *error = "cannot request rising edges on " + line.describe() + ": " + std::strerror(errno);
    gpiod_chip_close(chip);
    return nullptr;
  }
  return std::make_unique<GpiodEdges>(chip, l, line);
}

}  // namespace att
