// SPDX-License-Identifier: MIT
// The vibration stage against closed forms: the RMS of a sine after a first-order
// high-pass, clip counts of readings placed at and beside the clip codes, and the
// linear acceleration of known motions.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "attitude/rotation.hpp"
#include "attitude/vibration.hpp"

namespace att {
namespace {

constexpr double kPi = std::numbers::pi;

// |H| of y[n] = a (y[n-1] + x[n] - x[n-1]), a = RC / (RC + dt), RC = 1 / (2 pi fc), at
// f: H(z) = a (1 - z^-1) / (1 - a z^-1) on z = e^{j 2 pi f dt} (the z-transform of the
// difference equation).
double highpass_gain(double f_hz, double fc_hz, double dt_s) {
  const double rc = 1.0 / (2.0 * kPi * fc_hz);
  const double a = rc / (rc + dt_s);
  const std::complex<double> zi = std::polar(1.0, -2.0 * kPi * f_hz * dt_s);
  return std::abs(a * (1.0 - zi) / (1.0 - a * zi));
}

// GIVEN a sine of amplitude A at f on every accel and gyro axis (on top of gravity on
// z and a gyro offset), sampled at 1 kHz, WHEN two windows have passed, THEN the
// metric is A/sqrt(2) |H(f)|: the second window holds 1000 samples, a whole number of
// cycles, so the mean of sin^2 is exactly 1/2 once the start-up transient (RC = 16 ms)
// has died (e^-60 after the first window).
void expect_sine_rms(double f_hz, double amplitude) {
  VibrationParams p;  // 10 Hz, 1 s
  Vibration v(p);
  const double dt = 1e-3;
  for (int n = 0; n <= 2000; ++n) {
    ImuSample s;
    s.t_s = 5.0 + n * dt;
    const double x = amplitude * std::sin(2.0 * kPi * f_hz * n * dt);
    s.accel_g = Vec3(x, -x, -1.0 + x);
    s.gyro_dps = Vec3(0.3 + 10.0 * x, 10.0 * x, -10.0 * x);
    v.step(s);
  }
  const double want = amplitude / std::sqrt(2.0) * highpass_gain(f_hz, p.highpass_hz, dt);
  // Tolerance: one sample more or less in the window moves the mean of sin^2 by at most
  // 1/1000 of its value (0.05 % of the RMS); 0.2 % leaves margin.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(v.status().accel_g[static_cast<std::size_t>(i)], want, 2e-3 * want)
        << "accel axis " << i;
    EXPECT_NEAR(v.status().gyro_dps[static_cast<std::size_t>(i)], 10.0 * want, 2e-2 * want)
        << "gyro axis " << i;
  }
}

TEST(Vibration, SineAboveTheCutOffReadsItsRmsTimesTheHighPassGain) {
  expect_sine_rms(40.0, 0.5);  // |H| = 0.969: the continuous form (f/fc)/sqrt(1+(f/fc)^2) is 0.970
}

TEST(Vibration, SineBelowTheCutOffIsMostlyTakenOut) {
  expect_sine_rms(2.0, 0.5);  // |H| = 0.196: body motion, not vibration
}

TEST(Vibration, StillSensorReadsZeroWhateverItsOffsets) {
  Vibration v;
  for (int n = 0; n <= 2000; ++n) {
    ImuSample s;
    s.t_s = n * 1e-3;
    s.accel_g = Vec3(0.02, -0.01, -1.0);
    s.gyro_dps = Vec3(1.5, -0.7, 0.2);
    v.step(s);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT(v.status().accel_g[i], 1e-12);
    EXPECT_LT(v.status().gyro_dps[i], 1e-12);
  }
}

// GIVEN the MPU-6050's 8 g and 2000 deg/s LSBs (4096 LSB/g, 16.4 LSB/(deg/s)), WHEN
// readings land on the codes 32767, 32766, -32768, -32767, -32766 (counted) and 32765,
// -32765, 0 (not), THEN each axis counts exactly the five clipped ones it was given.
TEST(Vibration, ClipCountsTheReadingsWithinOneLsbOfFullScale) {
  const double accel_lsb_g = 1.0 / 4096.0;
  const double gyro_lsb_dps = 1.0 / 16.4;
  VibrationParams p;
  p.clip.accel_g = int16_clip_level(accel_lsb_g);
  p.clip.gyro_dps = int16_clip_level(gyro_lsb_dps);
  Vibration v(p);
  const int codes[] = {32767, 32766, -32768, -32767, -32766, 32765, -32765, 0};
  double t = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int code : codes) {
      ImuSample s;
      s.t_s = t += 1e-3;
      s.accel_g[axis] = code * accel_lsb_g;
      s.gyro_dps[(axis + 1) % 3] = code * gyro_lsb_dps;
      v.step(s);
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(v.status().accel_clip[i], 5u) << "accel axis " << i;
    EXPECT_EQ(v.status().gyro_clip[i], 5u) << "gyro axis " << i;
  }
}

TEST(Vibration, NoClipLevelsCountNothing) {
  Vibration v;
  ImuSample s;
  s.accel_g = Vec3(1e6, -1e6, 1e6);
  s.gyro_dps = Vec3(1e6, 1e6, 1e6);
  v.step(s);
  EXPECT_EQ(v.status().accel_clip[0] + v.status().gyro_clip[0], 0u);
}

// At rest at any attitude the accel reads -g (in body axes): the linear acceleration is
// zero in both frames.
TEST(LinearAccel, AtRestIsZeroAtAnyAttitude) {
  const Eigen::Quaterniond q = quat_from_euler(25.0 * kPi / 180.0, -12.0 * kPi / 180.0, 1.0);
  const Vec3 at_rest_body = q.conjugate() * Vec3(0.0, 0.0, -1.0);
  const LinearAccel a = linear_accel(q, at_rest_body);
  EXPECT_LT(a.body_g.norm(), 1e-12);
  EXPECT_LT(a.ned_g.norm(), 1e-12);
}

// Level, accelerating forward at 0.3 g: the accel reads (0.3, 0, -1); rolled 90 deg
// right (body y down) and braking at 0.2 g north: NED (-0.2, 0, 0), body (-0.2, 0, 0)
// as the body x still points north.
TEST(LinearAccel, KnownAccelerationInBothFrames) {
  LinearAccel a = linear_accel(Eigen::Quaterniond::Identity(), Vec3(0.3, 0.0, -1.0));
  EXPECT_NEAR((a.body_g - Vec3(0.3, 0.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.ned_g - Vec3(0.3, 0.0, 0.0)).norm(), 0.0, 1e-12);
  const Eigen::Quaterniond rolled = quat_from_euler(kPi / 2.0, 0.0, 0.0);
  // Body y points down: gravity's reaction (up) is along body -y.
  a = linear_accel(rolled, Vec3(-0.2, -1.0, 0.0));
  EXPECT_NEAR((a.body_g - Vec3(-0.2, 0.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.ned_g - Vec3(-0.2, 0.0, 0.0)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace att
