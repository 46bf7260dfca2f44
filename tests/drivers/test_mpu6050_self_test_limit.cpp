// SPDX-License-Identifier: MIT
// The self-test's pass limit at its edge: PS-MPU-6000A-00 rev 3.4, 6.1 (gyro) and 6.2
// (accel) allow a change from factory trim of -14 % .. +14 %. Noise-free windows put
// the response at 13.9 % and 14.1 % of the trim, on both sides, for a gyro and an accel
// axis: the first pass, the second fail. A limit moved by more than 0.1 % fails here.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/mpu6050/self_test.hpp"

namespace att::test {
namespace {

// n identical samples (no noise): axis (0..2 gyro, 3..5 accel) at `counts`, the rest 0.
mpu6050::SelfTestWindow still(int axis, int counts, int n = 40) {
  mpu6050::SelfTestWindow w;
  RawSample r;
  if (axis < 3)
    r.gyro[static_cast<std::size_t>(axis)] = static_cast<std::int16_t>(counts);
  else
    r.accel[static_cast<std::size_t>(axis - 3)] = static_cast<std::int16_t>(counts);
  for (int i = 0; i < n; ++i) w.add(r);
  return w;
}

// The verdict on `axis` for a response of `change` (fraction) from the trim of code 31,
// the largest trim (finest LSB steps): gyro 25 * 131 * 1.046^30 = 12623 LSB (RM 4.1),
// accel 4096 * 0.92 = 3768.3 LSB. The response is rounded to whole LSB: under 0.5 LSB,
// 0.013 % of the accel trim, well inside the 0.1 % either side of the limit.
struct Judged {
  bool passed = false;
  double change = 0.0;
};
Judged judge(int axis, double change) {
  const double ft = axis < 3 ? 25.0 * 131.0 * std::pow(1.046, 30) : 4096.0 * 0.92;
  const int off = 200;  // a zero offset, the same in both off windows
  const int on = off + static_cast<int>(std::lround(ft * (1.0 + change)));
  std::array<int, 6> codes{};
  codes[static_cast<std::size_t>(axis)] = 31;
  const SelfTestReport r = mpu6050::evaluate_self_test(
      mpu6050::SelfTestParams{}, codes, still(axis, off), still(axis, on), still(axis, off));
  return {r.axes[static_cast<std::size_t>(axis)].passed,
          r.axes[static_cast<std::size_t>(axis)].change};
}

}  // namespace

TEST(SelfTestLimit, ResponsesJustInsideFourteenPercentPassAndJustOutsideFail) {
  for (const int axis : {0, 3}) {  // gyro_x, accel_x
    for (const double sign : {1.0, -1.0}) {
      const Judged inside = judge(axis, sign * 0.139);
      EXPECT_NEAR(inside.change, sign * 0.139, 2e-4) << axis;
      EXPECT_TRUE(inside.passed) << "axis " << axis << " at " << inside.change;
      const Judged outside = judge(axis, sign * 0.141);
      EXPECT_NEAR(outside.change, sign * 0.141, 2e-4) << axis;
      EXPECT_FALSE(outside.passed) << "axis " << axis << " at " << outside.change;
    }
  }
}

}  // namespace att::test
