// SPDX-License-Identifier: MIT
#include "attitude/mounting.hpp"

#include <array>
#include <cmath>

#include <Eigen/Geometry>

namespace att {
namespace {

struct BaseRotation {
  std::string_view name;
  Eigen::Matrix3d r;
};

Eigen::Matrix3d rot_x(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// The six bases take the chip z axis to six distinct directions; with the four yaw
// turns about chip z they give all 24 axis-aligned rotations.
std::array<BaseRotation, 6> bases() {
  return {{{"none", Eigen::Matrix3d::Identity()},
           {"roll90", rot_x(90)},
           {"roll180", rot_x(180)},
           {"roll270", rot_x(270)},
           {"pitch90", rot_y(90)},
           {"pitch270", rot_y(270)}}};
}

// Axis-aligned matrices come out of AngleAxis with 1e-16 noise; snap them.
Eigen::Matrix3d snap(Eigen::Matrix3d m) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = std::round(m(i, j));
  return m;
}

std::string name_of(std::string_view base, int yaw) {
  std::string n(base);
  if (yaw == 0) return n;
  if (base == "none") return "yaw" + std::to_string(yaw);
  return n + "_yaw" + std::to_string(yaw);
}

}  // namespace

Eigen::Matrix3d LevelTrim::matrix() const { return rot_y(pitch_deg) * rot_x(roll_deg); }

LevelTrim level_trim_from_accel(const Vec3& f_body) {
  if (!(f_body.norm() > 0.0)) return {};
  constexpr double kDeg = 180.0 / M_PI;
  return {std::atan2(-f_body.y(), -f_body.z()) * kDeg,
          std::atan2(f_body.x(), std::hypot(f_body.y(), f_body.z())) * kDeg};
}

Mounting::Mounting() : r_body_chip_(snap(rot_x(180))) {}

std::vector<std::string> Mounting::rotation_names() {
  std::vector<std::string> names;
  for (const auto& b : bases())
    for (int yaw : {0, 90, 180, 270}) names.push_back(name_of(b.name, yaw));
  return names;
}

std::optional<Mounting> Mounting::from_name(std::string_view name, std::string* error) {
  for (const auto& b : bases())
    for (int yaw : {0, 90, 180, 270})
      if (name_of(b.name, yaw) == name) return Mounting(snap(b.r * rot_z(yaw)));
  if (error) {
    *error = "unknown rotation \"" + std::string(name) + "\"; expected one of:";
    for (const auto& n : rotation_names()) *error += " " + n;
  }
  return std::nullopt;
}

std::optional<Mounting> Mounting::from_matrix(const Eigen::Matrix3d& r, std::string* error) {
  if (!r.allFinite()) {
    if (error) *error = "rotation matrix has non-finite entries";
    return std::nullopt;
  }
  const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-6) {
    if (error)
      *error =
          "rotation matrix is not orthonormal (max |R^T R - I| = " + std::to_string(orth) + ")";
    return std::nullopt;
  }
  if (r.determinant() < 0.0) {
    if (error) *error = "rotation matrix has determinant -1 (a reflection, not a rotation)";
    return std::nullopt;
  }
  return Mounting(r);
}

}  // namespace att
