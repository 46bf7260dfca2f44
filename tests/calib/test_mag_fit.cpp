// SPDX-License-Identifier: MIT
// The magnetometer ellipsoid fit (mag_fit.hpp) on fields made from a known hard iron b and
// soft iron W: m = W^-1 (R u) + b + noise, u uniform on the unit sphere (or on the part
// of it a recording covers). The bounds come from the noise: with N samples of
// isotropic noise sigma per axis, radial information gives the centre a standard error of
// sigma sqrt(3 / N) per axis (the mean of u_i^2 is 1/3) and each term of W about
// (sigma / R) sqrt(15 / N) (the mean of u_i^2 u_j^2 is 1/15); the tests allow five of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Dense>

#include "calib/mag_fit.hpp"

using namespace att;
using namespace att::calib;

namespace {

using Mat3 = Eigen::Matrix3d;

struct Truth {
  Vec3 b = Vec3(120.0, -45.0, 300.0);  // a magnet-sized hard iron, µT
  Mat3 w;                              // symmetric, det 1
  double r_uT = 48.0;
  Truth() {
    Mat3 s;
    s << 1.10, 0.05, -0.03, 0.05, 0.95, 0.02, -0.03, 0.02, 1.00;
    w = s / std::cbrt(s.determinant());
  }
};

// Directions: uniform on the sphere, kept where keep(u) holds.
template <class Keep>
std::vector<Vec3> directions(std::size_t n, Keep keep, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> u;
  while (u.size() < n) {
    const Vec3 v(g(rng), g(rng), g(rng));
    if (v.norm() > 1e-3 && keep(v.normalized())) u.push_back(v.normalized());
  }
  return u;
}

std::vector<Vec3> fields(const Truth& t, const std::vector<Vec3>& u, double sigma_uT,
                         unsigned seed = 11) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sigma_uT);
  const Mat3 w_inv = t.w.inverse();
  std::vector<Vec3> m;
  for (const Vec3& d : u) m.push_back(w_inv * (t.r_uT * d) + t.b + Vec3(g(rng), g(rng), g(rng)));
  return m;
}

const auto kAll = [](const Vec3&) { return true; };

std::string refusal(const std::vector<Vec3>& m) {
  std::string err;
  EXPECT_FALSE(fit_mag(m, MagFitParams{}, &err));
  return err;
}

}  // namespace

TEST(MagFit, ExactEllipsoidIsRecoveredToRounding) {
  const Truth t;
  std::string err;
  const auto fit = fit_mag(fields(t, directions(500, kAll), 0.0), MagFitParams{}, &err);
  ASSERT_TRUE(fit) << err;
  EXPECT_EQ(fit->model, MagModel::ellipsoid);
  EXPECT_LT((fit->cal.offset_uT - t.b).norm(), 1e-7) << fit->cal.offset_uT.transpose();
  EXPECT_LT((fit->cal.soft_iron - t.w).cwiseAbs().maxCoeff(), 1e-9) << fit->cal.soft_iron;
  EXPECT_NEAR(*fit->cal.field_uT, t.r_uT, 1e-8);
  EXPECT_LT(*fit->cal.residual_uT, 1e-8);
  EXPECT_EQ(fit->samples, 500u);
  EXPECT_GE(fit->coverage, 0.95);
  // The corrected field of a sample taken along +x of the corrected frame points there.
  const Vec3 m = t.w.inverse() * Vec3(t.r_uT, 0, 0) + t.b;
  EXPECT_TRUE(apply_mag_cal(fit->cal, m).isApprox(Vec3(t.r_uT, 0, 0), 1e-9));
}

TEST(MagFit, NoisyEllipsoidWithinTheBoundsTheNoiseGives) {
  const Truth t;
  const double sigma = 0.3;  // µT, above the HMC5883L's 2 mG
  const std::size_t n = 2000;
  std::string err;
  const auto fit = fit_mag(fields(t, directions(n, kAll), sigma), MagFitParams{}, &err);
  ASSERT_TRUE(fit) << err;
  EXPECT_EQ(fit->model, MagModel::ellipsoid);
  const double se_b = sigma * std::sqrt(3.0 / n) * t.w.inverse().norm();
  const double se_w = sigma / t.r_uT * std::sqrt(15.0 / n);
  EXPECT_LT((fit->cal.offset_uT - t.b).cwiseAbs().maxCoeff(), 5 * se_b)
      << (fit->cal.offset_uT - t.b).transpose() << " se " << se_b;
  EXPECT_LT((fit->cal.soft_iron - t.w).cwiseAbs().maxCoeff(), 5 * se_w)
      << fit->cal.soft_iron - t.w << " se " << se_w;
  EXPECT_NEAR(*fit->cal.field_uT, t.r_uT, 5 * sigma / std::sqrt(double(n)) + t.r_uT * 5 * se_w);
  // The residual is the radial part of the noise, sigma, scaled by W (within 10 % of 1).
  EXPECT_GT(*fit->cal.residual_uT, 0.8 * sigma);
  EXPECT_LT(*fit->cal.residual_uT, 1.25 * sigma);
  EXPECT_EQ(fit->cal.soft_iron, fit->cal.soft_iron.transpose());
}

TEST(MagFit, OneRotationAxisIsRefusedForCoverage) {
  // The board turned about its z axis only: the field traces a cone about z (60 deg of
  // dip) or, with the axis horizontal, a great circle.
  const Truth t;
  for (double dip_deg : {60.0, 0.0}) {
    const double i = dip_deg * std::numbers::pi / 180.0;
    std::vector<Vec3> u;
    for (int k = 0; k < 1000; ++k) {
      const double a = 2 * std::numbers::pi * k / 1000.0;
      u.emplace_back(std::cos(i) * std::cos(a), std::cos(i) * std::sin(a), std::sin(i));
    }
    const std::string e = refusal(fields(t, u, 0.3));
    EXPECT_NE(e.find("coverage"), std::string::npos) << dip_deg << ": " << e;
    EXPECT_NE(e.find("not about one axis"), std::string::npos) << e;
  }
}

TEST(MagFit, PartialCoverageKeepsTheHardIronAlone) {
  // Yaw turns with tilts within 30 deg (directions within 30 deg of the horizontal
  // great circle) on a board without soft iron: the sphere fit, W = I, b recovered.
  Truth t;
  t.w = Mat3::Identity();
  const double sigma = 0.3;
  const std::size_t n = 2000;
  const auto band = [](const Vec3& u) { return std::fabs(u.z()) < 0.5; };
  std::string err;
  const auto fit = fit_mag(fields(t, directions(n, band), sigma), MagFitParams{}, &err);
  ASSERT_TRUE(fit) << err;
  EXPECT_EQ(fit->model, MagModel::sphere);
  EXPECT_NE(fit->sphere_reason.find("hard iron only"), std::string::npos) << fit->sphere_reason;
  EXPECT_EQ(fit->cal.soft_iron, Mat3::Identity());
  EXPECT_GE(fit->coverage, 0.35);
  EXPECT_LT(fit->coverage, 0.70);
  // Only the band's directions inform z: mean u_z^2 is 1/12 there, not 1/3.
  EXPECT_LT(std::fabs(fit->cal.offset_uT.x() - t.b.x()), 5 * sigma * std::sqrt(3.0 / n));
  EXPECT_LT(std::fabs(fit->cal.offset_uT.z() - t.b.z()), 5 * sigma * std::sqrt(12.0 / n));
  EXPECT_NEAR(*fit->cal.field_uT, t.r_uT, 5 * sigma / std::sqrt(double(n)));
  EXPECT_NE(mag_fit_report(*fit).find("model: sphere (hard iron only)"), std::string::npos);
}

TEST(MagFit, TheSphereFitGivesCentreRadiusSpreadAndCoverage) {
  // A sphere (W = I) seen over all directions: centre b and radius R within the noise's
  // bounds, the spread of |m - b| - R the noise itself (the radial part of it, sigma per
  // sample), all cells reached by 2000 uniform directions (a cell's chance to stay empty
  // is (1 - 1/100)^2000, 2e-9).
  Truth t;
  t.w = Mat3::Identity();
  const double sigma = 0.3;
  const std::size_t n = 2000;
  const auto all = fit_mag_sphere(fields(t, directions(n, kAll), sigma));
  ASSERT_TRUE(all);
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(std::fabs(all->centre_uT[i] - t.b[i]), 5 * sigma * std::sqrt(3.0 / n));
  EXPECT_NEAR(all->radius_uT, t.r_uT, 5 * sigma / std::sqrt(double(n)));
  EXPECT_NEAR(all->rms_uT, sigma, 5 * sigma / std::sqrt(2.0 * n));
  EXPECT_EQ(all->coverage, 1.0);
  // The northern hemisphere: its 50 cells and those the equator cuts (about 2 pi / 0.36
  // rad of them, half already counted), and the coverage fit_mag() reports for it.
  const auto north = [](const Vec3& u) { return u.z() > 0.0; };
  const std::vector<Vec3> half = fields(t, directions(n, north), sigma);
  const auto h = fit_mag_sphere(half);
  ASSERT_TRUE(h);
  EXPECT_GE(h->coverage, 0.50);
  EXPECT_LE(h->coverage, 0.50 + 0.5 * 2 * std::numbers::pi / 0.36 / 100 + 0.02);
  std::string err;
  const auto fit = fit_mag(half, MagFitParams{}, &err);
  ASSERT_TRUE(fit) << err;
  EXPECT_EQ(fit->coverage, h->coverage);
  // Too few samples, a NaN, a field that does not vary: none.
  EXPECT_FALSE(fit_mag_sphere({Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}));
  std::vector<Vec3> nan = half;
  nan[7].y() = std::nan("");
  EXPECT_FALSE(fit_mag_sphere(nan));
  EXPECT_FALSE(fit_mag_sphere(std::vector<Vec3>(200, t.b)));
}

TEST(MagFit, AQuadricThatIsNoEllipsoidIsRefused) {
  // A hyperboloid of one sheet, x^2 + y^2 - z^2 = R^2, seen in most directions.
  std::vector<Vec3> m;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 50; ++k) {
      const double v = -2.0 + 4.0 * i / 39.0, a = 2 * std::numbers::pi * k / 50.0;
      m.emplace_back(48.0 * std::cosh(v) * std::cos(a), 48.0 * std::cosh(v) * std::sin(a),
                     48.0 * std::sinh(v));
    }
  const std::string e = refusal(m);
  EXPECT_NE(e.find("do not lie on an ellipsoid"), std::string::npos) << e;
}

TEST(MagFit, ImplausibleAndDisturbedRecordingsAreRefused) {
  // W = diag(0.55, 1, 1 / 0.55), condition number 3.306: an ellipsoid, but no plausible one.
  Truth t;
  t.w = Vec3(0.55, 1.0, 1.0 / 0.55).asDiagonal();
  std::string e = refusal(fields(t, directions(1000, kAll), 0.0));
  EXPECT_NE(e.find("implausible: soft_iron has condition number 3.305"), std::string::npos) << e;
  // 3 µT of noise on 48 µT: a residual of 6 %, beyond 3 %.
  e = refusal(fields(Truth{}, directions(1000, kAll), 3.0));
  EXPECT_NE(e.find("residual rms"), std::string::npos) << e;
  EXPECT_NE(e.find("beyond 3 %"), std::string::npos) << e;
  // Too few samples; a field that does not change (the board never turned).
  e = refusal(fields(Truth{}, directions(99, kAll), 0.3));
  EXPECT_NE(e.find("99 field samples, the fit needs at least 100"), std::string::npos) << e;
  e = refusal(std::vector<Vec3>(500, Vec3(20, 5, -40)));
  EXPECT_NE(e.find("does not vary in three dimensions"), std::string::npos) << e;
}

TEST(MagFit, AFieldFarFromTheEarthsIsRefusedUnlessTheUserSaysSo) {
  // The Earth's total intensity is 22 to 67 uT (WMM); the fit accepts 10 to 140 uT. A
  // 0.005 uT field (a recording in tesla read as uT, say) and a 300 uT one are refused,
  // naming the radius; with any_field the same fits stand and find that radius.
  for (const double r_uT : {0.005, 5.0, 300.0}) {
    Truth t;
    t.b *= std::min(1.0, r_uT / t.r_uT);  // a hard iron of the field's order
    t.r_uT = r_uT;
    const auto m = fields(t, directions(500, kAll), 0.0);
    const std::string err = refusal(m);
    EXPECT_NE(err.find("is not the Earth's"), std::string::npos) << r_uT << ": " << err;
    MagFitParams p;
    p.any_field = true;
    std::string e;
    const auto fit = fit_mag(m, p, &e);
    ASSERT_TRUE(fit) << r_uT << ": " << e;
    EXPECT_NEAR(*fit->cal.field_uT, r_uT, 1e-6 * r_uT);
  }
  for (const double r_uT : {10.5, 22.0, 67.0, 139.0}) {
    Truth t;
    t.r_uT = r_uT;
    std::string e;
    EXPECT_TRUE(fit_mag(fields(t, directions(500, kAll), 0.0), MagFitParams{}, &e))
        << r_uT << ": " << e;
  }
}

TEST(MagFit, CoverageCellsHaveNearlyEqualAreas) {
  // Uniform directions fill every cell in proportion to its area: 100 cells, 40000
  // directions, 400 each give or take sqrt(400) = 20 from chance; the Voronoi cells of
  // the lattice differ by some per cent on top.
  std::vector<int> count(kMagCoverageCells, 0);
  for (const Vec3& u : directions(40000, kAll, 3)) ++count[mag_coverage_cell(u)];
  for (std::size_t i = 0; i < kMagCoverageCells; ++i) {
    EXPECT_GT(count[i], 300) << i;
    EXPECT_LT(count[i], 500) << i;
  }
  // Opposite directions are different cells; the coverage of one direction is one cell.
  EXPECT_NE(mag_coverage_cell(Vec3(0, 0, 1)), mag_coverage_cell(Vec3(0, 0, -1)));
  EXPECT_EQ(mag_coverage({Vec3(1, 2, 3), Vec3(2, 4, 6)}, MagCal{}), 1.0 / kMagCoverageCells);
}
