#pragma once
// The sensor as the loop sees it: an MPU-6050 driver over either the Linux i2c-dev bus
// or the register-level simulator, built from [sensor].
#include <memory>
#include <string>

#include "config.hpp"
#include "drivers/bus.hpp"
#include "drivers/clock.hpp"
#include "drivers/mpu6050.hpp"
#include "drivers/sim/mpu6050_sim.hpp"

namespace att {

// Simulation time: seconds since the daemon started, on CLOCK_MONOTONIC.
class SinceStartClock final : public Clock {
 public:
  explicit SinceStartClock(Clock& base) : base_(base), start_s_(base.now_s()) {}
  double now_s() override { return base_.now_s() - start_s_; }
  void sleep_s(double duration_s) override { base_.sleep_s(duration_s); }

 private:
  Clock& base_;
  double start_s_;
};

struct SensorStack {
  MonotonicClock clock;  // driver timestamps: CLOCK_MONOTONIC
  std::unique_ptr<SinceStartClock> sim_clock;
  std::unique_ptr<Bus> bus;
  sim::Mpu6050Sim* sim = nullptr;  // set when driver = "sim"
  std::unique_ptr<Mpu6050> driver;
};

// Opens the bus (or builds the simulator). Null with *error on failure.
std::unique_ptr<SensorStack> make_sensor_stack(const Config& cfg, std::string* error);

}  // namespace att
