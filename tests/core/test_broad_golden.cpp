// SPDX-License-Identifier: MIT
// The estimator's output on every BROAD trial (Laidig et al., Data 6(7):72, 2021), in 6D
// (the defaults) and 9D (the trial's field to the heading step after each IMU step, as
// replay does), held against the same run of an earlier build: a change meant to make
// the estimator cheaper must not move the attitude by more than 1e-6 deg, nor its 1-sigma.
//
// The earlier output is not in the repository: a build of the commit to compare against
// writes it (ATT_GOLDEN_WRITE=1 ./test_core --gtest_filter='BroadGolden.*'), into
// $ATT_GOLDEN_DIR or, by default, ../shared/golden/estimator-cost beside the checkout.
// Each file holds, per accepted step, q_nb (w, x, y, z) and the roll/pitch and yaw
// 1-sigma, as raw doubles. Without BROAD or without those files every test here reports
// SKIPPED and says which is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "attitude/pipeline.hpp"
#include "broad.hpp"

namespace {

const char* const kTrials[] = {
    "01_undisturbed_slow_rotation_A",    "04_undisturbed_slow_rotation_with_breaks_A",
    "06_undisturbed_fast_rotation_A",    "08_undisturbed_fast_rotation_with_breaks_A",
    "10_undisturbed_slow_translation_A", "15_undisturbed_fast_translation_A",
    "21_undisturbed_fast_combined",      "28_disturbed_stationary_magnet_A",
    "32_disturbed_attached_magnet_1cm"};
constexpr int kValuesPerStep = 6;  // qw, qx, qy, qz, tilt sigma, yaw sigma
constexpr double kToleranceDeg = 1e-6;
constexpr double kDegPerRad = 180.0 / M_PI;

std::filesystem::path golden_dir() {
  const char* env = std::getenv("ATT_GOLDEN_DIR");
  return env && *env
             ? std::filesystem::path(env)
             : std::filesystem::path(ATT_BROAD_DIR) / ".." / ".." / "golden" / "estimator-cost";
}

// Every accepted step's values, through the daemon's Pipeline as broad_eval runs it.
std::vector<double> run(const att::broad::Trial& trial, bool with_mag) {
  std::string error;
  att::PipelineParams params;
  params.mounting = *att::Mounting::from_matrix(Eigen::Matrix3d::Identity(), &error);
  att::Pipeline pipeline(params);
  std::vector<double> v;
  v.reserve(trial.samples.size() * kValuesPerStep);
  for (std::size_t i = 0; i < trial.samples.size(); ++i) {
    att::PipelineOutput o = pipeline.step(trial.samples[i]);
    if (with_mag) pipeline.step_mag(att::MagSample{trial.samples[i].t_s, trial.mag_uT[i]}, &o);
    if (!o.accepted) continue;
    const Eigen::Quaterniond& q = o.att.q_nb;
    v.insert(v.end(), {q.w(), q.x(), q.y(), q.z(), o.std.roll_deg, o.std.yaw_deg});
  }
  return v;
}

// The rotation angle between two attitudes, deg: 2 atan2(|vec|, |w|) of q_a^-1 q_b, which
// keeps its precision near zero (acos of the dot product would not).
double angle_between_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond e = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w())) * kDegPerRad;
}

void check(bool with_mag) {
  const std::filesystem::path data = ATT_BROAD_DIR;
  if (!std::filesystem::exists(data / (std::string(kTrials[0]) + ".csv")))
    GTEST_SKIP() << "BROAD data not found at " ATT_BROAD_DIR " (../shared/datasets/broad)";
  const bool write = std::getenv("ATT_GOLDEN_WRITE") != nullptr;
  const std::filesystem::path dir = golden_dir();
  const char* suffix = with_mag ? ".9d.bin" : ".6d.bin";
  if (!write && !std::filesystem::exists(dir / (std::string(kTrials[0]) + suffix)))
    GTEST_SKIP() << "no earlier output in " << dir.string()
                 << ": write it with a build of the commit to compare against (ATT_GOLDEN_WRITE=1)";
  if (write) std::filesystem::create_directories(dir);
  for (const char* name : kTrials) {
    std::string error;
    const auto trial =
        att::broad::read_trial_csv((data / (std::string(name) + ".csv")).string(), &error);
    ASSERT_TRUE(trial) << error;
    const std::vector<double> now = run(*trial, with_mag);
    const std::filesystem::path file = dir / (std::string(name) + suffix);
    if (write) {
      std::ofstream f(file, std::ios::binary | std::ios::trunc);
      f.write(reinterpret_cast<const char*>(now.data()),
              static_cast<std::streamsize>(now.size() * sizeof(double)));
      ASSERT_TRUE(f.good()) << file;
      continue;
    }
    std::ifstream f(file, std::ios::binary);
    ASSERT_TRUE(f.good()) << file;
    std::vector<double> before(now.size() + 1);
    f.read(reinterpret_cast<char*>(before.data()),
           static_cast<std::streamsize>(before.size() * sizeof(double)));
    ASSERT_EQ(static_cast<std::size_t>(f.gcount()), now.size() * sizeof(double))
        << name << ": a different number of accepted steps";
    double worst_q = 0.0, worst_sigma = 0.0;
    for (std::size_t i = 0; i < now.size(); i += kValuesPerStep) {
      const Eigen::Quaterniond qb(before[i], before[i + 1], before[i + 2], before[i + 3]);
      const Eigen::Quaterniond qn(now[i], now[i + 1], now[i + 2], now[i + 3]);
      worst_q = std::max(worst_q, angle_between_deg(qb, qn));
      worst_sigma = std::max({worst_sigma, std::abs(before[i + 4] - now[i + 4]),
                              std::abs(before[i + 5] - now[i + 5])});
    }
    EXPECT_LE(worst_q, kToleranceDeg) << name;
    EXPECT_LE(worst_sigma, kToleranceDeg) << name;
    std::printf("%s %s: largest attitude change %.3g deg, sigma %.3g deg over %zu steps\n", name,
                with_mag ? "9D" : "6D", worst_q, worst_sigma, now.size() / kValuesPerStep);
  }
}

TEST(BroadGolden, SixDimensionalAttitudeAndSigmaWithin1e6DegOfTheEarlierBuild) { check(false); }
TEST(BroadGolden, NineDimensionalAttitudeAndSigmaWithin1e6DegOfTheEarlierBuild) { check(true); }

}  // namespace
