// SPDX-License-Identifier: MIT
// The FIFO through the real driver on the register-level simulator. The truth is the
// chip's sample clock in closed form: 1 kHz nominal (DLPF on, SMPLRT_DIV 0), off by the
// simulated oscillator error, so sample k is made at k * P_true on the clock; the
// scenario's gyro X is a ramp of the clock time, so every delivered sample says when it
// was made.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "harness.hpp"

namespace att::test {
namespace {

using mpu6050::addr;
using mpu6050::Register;

constexpr double kOscError = 0.03;                      // the chip samples 3 % fast
constexpr double kTruePeriod = 1e-3 / (1 + kOscError);  // s
constexpr double kRampDpsPerS = 20.0;                   // gyro X = 20 deg/s per s of clock
constexpr double kStart = 100.0;                        // the rig's clock starts here, s

sim::Scenario ramp_scenario() {
  sim::Scenario s;
  s.chip_source = [](double t_s) {
    ImuSample x;
    x.t_s = t_s;
    x.accel_g = Vec3(0.0, 0.0, 1.0);
    x.gyro_dps = Vec3(kRampDpsPerS * (t_s - kStart), 0.0, 0.0);
    x.temp_c = 25.0;
    return x;
  };
  return s;
}

Mpu6050Config fifo_config() {
  Mpu6050Config c;
  c.gyro_range = GyroRange::dps250;  // 131 LSB/(deg/s): 2.5 LSB between samples
  c.fifo = true;
  return c;
}

sim::SimParams sim_params(std::size_t max_read = 8192) {
  sim::SimParams p;
  p.log_transfers = true;
  p.oscillator_error = kOscError;
  p.max_read_bytes = max_read;
  return p;
}

// Clock time a delivered sample was made, from its gyro X.
double made_at(const ImuSample& s) { return kStart + s.gyro_dps.x() / kRampDpsPerS; }

struct FifoRig : Rig {
  explicit FifoRig(std::size_t max_read = 8192)
      : Rig(ramp_scenario(), fifo_config(), sim_params(max_read)) {
    EXPECT_TRUE(driver.init()) << driver.last_error();
  }
  // Loop ticks every dt_s for duration_s; every delivered sample appended to *all.
  void run(double duration_s, std::vector<ImuSample>* all, double dt_s = 0.005) {
    const auto n = static_cast<int>(std::lround(duration_s / dt_s));
    for (int i = 0; i < n; ++i) {
      clock.advance(dt_s);
      driver.read(&batch);
      EXPECT_NE(batch.status, SensorStatus::bus_error);
      for (const ImuSample& s : batch.view()) all->push_back(s);
      lost += batch.lost;
      if (batch.flags & kFlagSamplesLost) ++flagged;
    }
  }
  SensorBatch batch;
  std::uint64_t lost = 0;
  int flagged = 0;
};

// Every sample in order, one chip period apart, none twice, none missing, and the
// whole sample (accel, temp) intact.
void expect_contiguous(const std::vector<ImuSample>& all, std::size_t from, std::size_t to) {
  const double step_dps = kRampDpsPerS * kTruePeriod;  // 0.0194 deg/s, 2.5 LSB
  for (std::size_t i = from + 1; i < to; ++i) {
    const double d = all[i].gyro_dps.x() - all[i - 1].gyro_dps.x();
    ASSERT_NEAR(d, step_dps, 0.5 * step_dps) << "sample " << i;
  }
  for (std::size_t i = from; i < to; ++i) {
    ASSERT_NEAR(all[i].accel_g.z(), 1.0, 1e-3) << "sample " << i;
    ASSERT_NEAR(all[i].accel_g.x(), 0.0, 1e-3) << "sample " << i;
    ASSERT_NEAR(all[i].temp_c, 25.0, 0.01) << "sample " << i;
  }
}

TEST(Mpu6050Fifo, ConfiguresAccelTempGyroIntoTheFifo) {
  FifoRig rig;
  EXPECT_EQ(rig.chip.peek(addr(Register::FIFO_EN)), 0xF8);    // TEMP XG YG ZG ACCEL
  EXPECT_EQ(rig.chip.peek(addr(Register::USER_CTRL)), 0x40);  // FIFO_EN
}

// GIVEN a 1 kHz chip 3 % fast read by a 200 Hz loop, WHEN 5 s pass, THEN the driver
// delivers every sample the chip made (5 s x 1030 Hz), in order, each dated within a
// period and a half of when it was made, and the period estimate is within 0.1 %.
TEST(Mpu6050Fifo, DeliversEverySampleInOrderOnTheChipClock) {
  FifoRig rig;
  std::vector<ImuSample> all;
  rig.run(5.0, &all);
  // The first read resets the FIFO; from then on nothing is lost.
  EXPECT_NEAR(static_cast<double>(all.size()), (5.0 - 0.005) / kTruePeriod, 2.0);
  expect_contiguous(all, 0, all.size());
  EXPECT_EQ(rig.lost, 0u);
  EXPECT_EQ(rig.driver.counters().lost_samples, 0u);
  EXPECT_EQ(rig.driver.counters().samples, all.size());
  const SampleClockReport clk = rig.driver.sample_clock();
  EXPECT_DOUBLE_EQ(clk.nominal_period_s, 1e-3);
  EXPECT_NEAR(clk.estimated_period_s / kTruePeriod, 1.0, 1e-3);
  EXPECT_NEAR(clk.drift_ppm(), (1.0 / (1 + kOscError) - 1.0) * 1e6, 1000.0);
  for (std::size_t i = all.size() / 2; i < all.size(); ++i) {
    const double late = all[i].t_s - made_at(all[i]);
    ASSERT_GT(late, -0.5e-3) << i;  // gyro X resolves the time to 0.4 ms
    ASSERT_LT(late, 1.5 * kTruePeriod + 0.5e-3) << i;
    if (i > all.size() / 2) {
      ASSERT_NEAR(all[i].t_s - all[i - 1].t_s, kTruePeriod, 0.03 * kTruePeriod) << i;
    }
  }
}

// As few transactions as the adapter allows: with plain I2C one FIFO_R_W read per
// batch; with an SMBus-only adapter (32 bytes) a 5-sample batch (70 bytes) takes three.
TEST(Mpu6050Fifo, ReadsABatchInTheFewestTransfersTheAdapterAllows) {
  for (std::size_t max_read : {std::size_t{8192}, std::size_t{32}}) {
    FifoRig rig(max_read);
    std::vector<ImuSample> all;
    rig.run(0.1, &all);  // settle after the reset
    rig.chip.clear_log();
    const std::size_t before = all.size();
    rig.run(0.005, &all);
    const std::size_t bytes = (all.size() - before) * 14;
    ASSERT_GT(bytes, 0u);
    std::size_t fifo_reads = 0;
    for (const sim::Transfer& t : rig.chip.log())
      if (!t.write && t.reg == addr(Register::FIFO_R_W)) ++fifo_reads;
    EXPECT_EQ(fifo_reads, (bytes + max_read - 1) / max_read) << "max_read " << max_read;
    expect_contiguous(all, 0, all.size());
  }
}

// GIVEN a running stream, WHEN the loop stalls for 0.5 s (the FIFO holds 73 samples,
// 71 ms), THEN the next read finds FIFO_OFLOW, resets the FIFO, counts as lost every
// sample made since the last drain (the stall plus one tick, x the chip's rate), flags
// the next batch, and delivers no byte of the overflowed FIFO.
TEST(Mpu6050Fifo, OverflowResetsAndCountsTheLostSamples) {
  FifoRig rig;
  std::vector<ImuSample> all;
  rig.run(2.0, &all);
  const std::size_t before = all.size();
  const double stall_s = 0.5;
  rig.clock.advance(stall_s);
  rig.run(1.0, &all);
  const double expected_lost = (stall_s + 0.005) / kTruePeriod;  // 520
  EXPECT_NEAR(static_cast<double>(rig.lost), expected_lost, 1.0);
  EXPECT_EQ(rig.driver.counters().lost_samples, rig.lost);
  EXPECT_EQ(rig.driver.counters().fifo_overflows, 1u);
  EXPECT_GE(rig.chip.counters().fifo_overflows, 1u);
  EXPECT_EQ(rig.flagged, 2);  // the overflow's read and the first batch after it
  // Before and after: contiguous; across: a jump of exactly the lost samples.
  expect_contiguous(all, 0, before);
  expect_contiguous(all, before, all.size());
  const double gap = (made_at(all[before]) - made_at(all[before - 1])) / kTruePeriod;
  EXPECT_NEAR(gap, expected_lost + 1.0, 1.5);
  EXPECT_EQ(rig.chip.peek(addr(Register::INT_STATUS)) & mpu6050::FIFO_OFLOW, 0);
}

// GIVEN a FIFO that lost its alignment (3 bytes read by someone else), THEN the count
// is not a whole number of samples: reset, counted, and no shifted sample delivered.
TEST(Mpu6050Fifo, MisalignedCountNeverReachesTheFilter) {
  FifoRig rig;
  std::vector<ImuSample> all;
  rig.run(0.5, &all);
  const std::size_t before = all.size();
  rig.clock.advance(0.003);
  std::uint8_t junk[3];
  ASSERT_FALSE(rig.chip.read_block(addr(Register::FIFO_R_W), junk, 3));
  rig.run(0.5, &all);
  EXPECT_EQ(rig.driver.counters().fifo_misaligned, 1u);
  EXPECT_EQ(rig.driver.counters().fifo_overflows, 0u);
  EXPECT_NEAR(static_cast<double>(rig.lost), 0.008 / kTruePeriod, 1.0);
  expect_contiguous(all, 0, before);
  expect_contiguous(all, before, all.size());
}

// A FIFO_R_W read that fails half-way leaves the stream at an unknown byte: the driver
// resets before reading on, and every sample it delivers is whole.
TEST(Mpu6050Fifo, AFailedFifoReadResynchronises) {
  FifoRig rig(32);
  std::vector<ImuSample> all;
  rig.run(0.5, &all);
  rig.chip.faults().error_every_k = 7;  // some transfers of most batches fail
  rig.chip.faults().errors_window = {rig.clock.now_s(), rig.clock.now_s() + 0.2};
  for (int i = 0; i < 200; ++i) {
    rig.clock.advance(0.005);
    rig.driver.read(&rig.batch);
    for (const ImuSample& s : rig.batch.view()) all.push_back(s);
  }
  EXPECT_GT(rig.driver.counters().fifo_resets, 2u);
  for (const ImuSample& s : all) {
    ASSERT_NEAR(s.accel_g.z(), 1.0, 1e-3);
    ASSERT_NEAR(s.temp_c, 25.0, 0.01);
  }
}

// The simulator against the register map on its own: the chip's own rate, the byte
// order, overflow at 1024 bytes, FIFO_RESET only with FIFO_EN 0.
TEST(Mpu6050SimFifo, FillsAtTheChipRateInRegisterOrderAndOverflowsAt1024) {
  ManualClock clock(0.0);
  sim::Mpu6050Sim chip(clock, ramp_scenario(), sim_params());
  ASSERT_FALSE(chip.write_reg(addr(Register::PWR_MGMT_1), 0x01));  // awake
  ASSERT_FALSE(chip.write_reg(addr(Register::SMPLRT_DIV), 4));     // 1 kHz / 5 = 200 Hz
  ASSERT_FALSE(chip.write_reg(addr(Register::CONFIG), 3));         // DLPF on
  ASSERT_FALSE(chip.write_reg(addr(Register::FIFO_EN), mpu6050::ACCEL_FIFO_EN));
  ASSERT_FALSE(chip.write_reg(addr(Register::USER_CTRL), mpu6050::FIFO_EN_BIT));
  const double period = 1.0 / (200.0 * (1 + kOscError));
  clock.advance(0.1);
  std::uint8_t cnt[2];
  ASSERT_FALSE(chip.read_block(addr(Register::FIFO_COUNTH), cnt, 2));
  const int bytes = cnt[0] << 8 | cnt[1];
  // Accel only: 6 bytes a sample; the sample clock's phase is the chip's own, so 0.1 s
  // holds floor or ceil of 0.1 s / period samples.
  EXPECT_EQ(bytes % 6, 0);
  EXPECT_NEAR(bytes / 6, 0.1 / period, 1.0);
  std::uint8_t b[6];
  ASSERT_FALSE(chip.read_block(addr(Register::FIFO_R_W), b, 6));
  EXPECT_EQ(b[4] << 8 | b[5], 16384);  // ACCEL_ZOUT (1 g at the reset's +-2 g) 5th and 6th
  // FIFO_RESET while FIFO_EN is set does nothing; with it clear the FIFO empties.
  ASSERT_FALSE(
      chip.write_reg(addr(Register::USER_CTRL), mpu6050::FIFO_EN_BIT | mpu6050::FIFO_RESET));
  EXPECT_EQ(chip.fifo_size(), static_cast<std::size_t>(bytes - 6));
  ASSERT_FALSE(chip.write_reg(addr(Register::USER_CTRL), mpu6050::FIFO_RESET));
  EXPECT_EQ(chip.fifo_size(), 0u);
  ASSERT_FALSE(chip.write_reg(addr(Register::USER_CTRL), mpu6050::FIFO_EN_BIT));
  // 1024 / 6 = 170.7 samples fit; one more overflows and sets FIFO_OFLOW_INT.
  clock.advance(171.5 * period);
  std::uint8_t st = 0;
  ASSERT_FALSE(chip.read_block(addr(Register::INT_STATUS), &st, 1));
  EXPECT_EQ(st & mpu6050::FIFO_OFLOW, mpu6050::FIFO_OFLOW);
  EXPECT_EQ(chip.fifo_size(), 1024u);
  ASSERT_FALSE(chip.read_block(addr(Register::INT_STATUS), &st, 1));
  EXPECT_EQ(st & mpu6050::FIFO_OFLOW, 0);  // cleared by the read
}

// The data-ready pin (sensor.drdy_gpio): INT_ENABLE DATA_RDY_EN (bit 0) and INT_PIN_CFG 0,
// active high, push-pull, a 50 us pulse (register map, 4.15 and 4.16); off without it.
TEST(Mpu6050DataReady, EnablesTheDataReadyInterruptOnlyWhenAsked) {
  Mpu6050Config with = fifo_config();
  with.data_ready_int = true;
  Rig on(ramp_scenario(), with, sim_params());
  ASSERT_TRUE(on.driver.init()) << on.driver.last_error();
  EXPECT_EQ(on.chip.peek(addr(Register::INT_ENABLE)), 0x01);
  EXPECT_EQ(on.chip.peek(addr(Register::INT_PIN_CFG)), 0x00);
  FifoRig off;
  EXPECT_EQ(off.chip.peek(addr(Register::INT_ENABLE)), 0x00);
}

// The chip's data-ready edges: its sample clock ticks, every kTruePeriod from the
// simulator's next tick as of the last transfer. The newest at or before t_s:
double newest_made_by(const Rig& rig, double t_s) {
  const double next = rig.chip.next_sample_s();
  return next + std::floor((t_s - next) / kTruePeriod) * kTruePeriod;
}

// GIVEN a read 0.1 ms after the edge of the newest sample, THEN that sample is dated by
// the edge; GIVEN a read 0.7 periods after it (a newer sample may be in), by the read.
// The first batch after the FIFO reset has no timeline to continue: exact times.
TEST(Mpu6050DataReady, TheNewestSampleIsDatedByAFreshEdgeOnly) {
  for (const double after : {1e-4, 0.7 * kTruePeriod}) {
    FifoRig rig;
    rig.clock.advance(0.005);
    rig.driver.read(&rig.batch);  // resets the FIFO
    const double edge = newest_made_by(rig, rig.clock.now_s() + 0.005);
    rig.clock.set(edge + after);
    rig.driver.read_after_edge(&rig.batch, edge);
    ASSERT_EQ(rig.batch.status, SensorStatus::ok);
    ASSERT_GT(rig.batch.size, 0u);
    const ImuSample& newest = rig.batch.samples[rig.batch.size - 1];
    EXPECT_DOUBLE_EQ(newest.t_s, after < 0.5 * kTruePeriod ? edge : edge + after) << after;
    EXPECT_NEAR(made_at(newest), edge, 0.5e-3);  // it is the edge's sample (gyro ramp)
  }
}

// GIVEN a 200 Hz loop that reads 0.1 ms after each edge, WHEN 5 s pass, THEN every sample
// sits within 5 % of a period of when the chip made it (its gyro ramp gives that time
// to 0.4 ms: the chip's tick nearest it is the exact time). Dated by the reads instead, they lag by
// up to a period (half a period on average).
TEST(Mpu6050DataReady, EdgesPutTheTimelineOnTheChipsSampleTimes) {
  FifoRig rig;
  std::vector<ImuSample> all;
  for (int i = 1; i <= 1000; ++i) {
    const double edge = newest_made_by(rig, kStart + 0.005 * i);
    rig.clock.set(edge + 1e-4);
    rig.driver.read_after_edge(&rig.batch, edge);
    for (const ImuSample& s : rig.batch.view()) all.push_back(s);
  }
  ASSERT_GT(all.size(), 4000u);
  double worst = 0.0;
  for (std::size_t i = all.size() / 2; i < all.size(); ++i) {
    const double made = newest_made_by(rig, made_at(all[i]) + 0.5 * kTruePeriod);
    worst = std::max(worst, std::fabs(all[i].t_s - made));
  }
  EXPECT_LT(worst, 0.05 * kTruePeriod);
}

}  // namespace
}  // namespace att::test
