// SPDX-License-Identifier: MIT
// Mounting rotations: chip frame -> FRD body frame.
#include <gtest/gtest.h>

#include <set>

#include <Eigen/Dense>

#include "attitude/mounting.hpp"

using namespace att;

static Vec3 body(const Mounting& m, const Vec3& chip) { return m.apply(chip); }

TEST(Mounting, TwentyFourDistinctProperRotations) {
  const auto names = Mounting::rotation_names();
  ASSERT_EQ(names.size(), 24u);
  std::set<std::vector<int>> seen;
  for (const auto& n : names) {
    std::string err;
    auto m = Mounting::from_name(n, &err);
    ASSERT_TRUE(m) << n << ": " << err;
    const auto& r = m->matrix();
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12) << n;
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << n;
    std::vector<int> key;
    for (int i = 0; i < 9; ++i) key.push_back(static_cast<int>(r.data()[i]));
    seen.insert(key);
  }
  EXPECT_EQ(seen.size(), 24u);  // every axis-aligned rotation, once
}

TEST(Mounting, DefaultIsRoll180ChipZUpBoardFlat) {
  const Mounting m;
  // Chip X forward stays forward; chip Z up becomes body -z (up in FRD).
  EXPECT_TRUE(body(m, Vec3::UnitX()).isApprox(Vec3::UnitX()));
  EXPECT_TRUE(body(m, Vec3::UnitZ()).isApprox(-Vec3::UnitZ()));
  EXPECT_TRUE(body(m, Vec3::UnitY()).isApprox(-Vec3::UnitY()));
  // At rest, flat: the chip reads +1 g on its Z (pointing up) -> body (0, 0, -1) g.
  EXPECT_TRUE(body(m, Vec3(0, 0, 1)).isApprox(Vec3(0, 0, -1)));
}

TEST(Mounting, NamedRotationsTurnTheWayTheirNamesSay) {
  std::string err;
  // yaw90: right-handed +90 deg about z takes x to y.
  auto y90 = Mounting::from_name("yaw90", &err);
  ASSERT_TRUE(y90);
  EXPECT_TRUE(body(*y90, Vec3::UnitX()).isApprox(Vec3::UnitY()));
  // pitch90: +90 deg about y takes z to x.
  auto p90 = Mounting::from_name("pitch90", &err);
  ASSERT_TRUE(p90);
  EXPECT_TRUE(body(*p90, Vec3::UnitZ()).isApprox(Vec3::UnitX()));
  // roll90: +90 deg about x takes y to z.
  auto r90 = Mounting::from_name("roll90", &err);
  ASSERT_TRUE(r90);
  EXPECT_TRUE(body(*r90, Vec3::UnitY()).isApprox(Vec3::UnitZ()));
  // roll180_yaw90: first yaw90 (x -> y) then roll180 (y -> -y).
  auto ry = Mounting::from_name("roll180_yaw90", &err);
  ASSERT_TRUE(ry);
  EXPECT_TRUE(body(*ry, Vec3::UnitX()).isApprox(-Vec3::UnitY()));
}

TEST(Mounting, UnknownNameListsTheValidOnes) {
  std::string err;
  EXPECT_FALSE(Mounting::from_name("roll45", &err));
  EXPECT_NE(err.find("roll45"), std::string::npos);
  EXPECT_NE(err.find("pitch270_yaw180"), std::string::npos);
}

TEST(Mounting, MatrixMustBeAProperRotation) {
  std::string err;
  Eigen::Matrix3d reflect = Eigen::Matrix3d::Identity();
  reflect(2, 2) = -1;
  EXPECT_FALSE(Mounting::from_matrix(reflect, &err));
  EXPECT_NE(err.find("determinant"), std::string::npos);
  Eigen::Matrix3d scaled = 1.1 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(Mounting::from_matrix(scaled, &err));
  EXPECT_NE(err.find("orthonormal"), std::string::npos);
  const double c = std::cos(0.3), s = std::sin(0.3);
  Eigen::Matrix3d rz;
  rz << c, -s, 0, s, c, 0, 0, 0, 1;
  auto m = Mounting::from_matrix(rz, &err);
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->apply(Vec3::UnitX()).isApprox(Vec3(c, s, 0)));
}

// The level trim, closed form: a body tilted roll r, pitch p (C_nb = Ry(p) Rx(r)) reads
// the specific force f = (sin p, -sin r cos p, -cos r cos p) at rest; the trim from it
// is (r, p), and its matrix levels f to (0, 0, -1) exactly. The order matters: Rx(r) Ry(p)
// does not level it.
TEST(LevelTrim, TheTrimOfATiltedBodyLevelsIt) {
  const double r = 2.5 * M_PI / 180.0, p = -1.5 * M_PI / 180.0;
  const Vec3 f(std::sin(p), -std::sin(r) * std::cos(p), -std::cos(r) * std::cos(p));
  const LevelTrim t = level_trim_from_accel(2.0 * f);  // any length
  EXPECT_NEAR(t.roll_deg, 2.5, 1e-12);
  EXPECT_NEAR(t.pitch_deg, -1.5, 1e-12);
  const Eigen::Matrix3d m = t.matrix();
  EXPECT_LT((m * f - Vec3(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((m.transpose() * m - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Matrix3d wrong_order = Eigen::AngleAxisd(r, Vec3::UnitX()).toRotationMatrix() *
                                      Eigen::AngleAxisd(p, Vec3::UnitY()).toRotationMatrix();
  EXPECT_GT((wrong_order * f - Vec3(0, 0, -1)).norm(), 1e-5);
  // Trimmed mounting: the trim after the chip -> body rotation.
  const Mounting mount;
  EXPECT_LT((mount.trimmed(t).matrix() - m * mount.matrix()).norm(), 1e-15);
  EXPECT_EQ(level_trim_from_accel(Vec3::Zero()).roll_deg, 0.0);
}
