// SPDX-License-Identifier: MIT
#include "mag_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Dense>

namespace att::calib {
namespace {

using Mat3 = Eigen::Matrix3d;

// The Fibonacci lattice: z evenly spaced in (-1, 1) (equal areas, Archimedes), longitude
// stepped by the golden angle.
const std::array<Vec3, kMagCoverageCells>& lattice() {
  static const std::array<Vec3, kMagCoverageCells> points = [] {
    std::array<Vec3, kMagCoverageCells> p;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (std::size_t i = 0; i < kMagCoverageCells; ++i) {
      const double k = static_cast<double>(i) + 0.5;
      const double z = 1.0 - 2.0 * k / static_cast<double>(kMagCoverageCells);
      const double r = std::sqrt(1.0 - z * z);
      p[i] = Vec3(r * std::cos(k * golden), r * std::sin(k * golden), z);
    }
    return p;
  }();
  return points;
}

// The samples centred on their mean and divided by their rms distance from it.
struct Normalised {
  Vec3 mean = Vec3::Zero();
  double scale = 1.0;
  std::vector<Vec3> x;
};

Normalised normalise(const std::vector<Vec3>& m) {
  Normalised n;
  for (const Vec3& v : m) n.mean += v;
  n.mean /= static_cast<double>(m.size());
  double ss = 0.0;
  for (const Vec3& v : m) ss += (v - n.mean).squaredNorm();
  n.scale = std::sqrt(ss / static_cast<double>(m.size()));
  n.x.reserve(m.size());
  for (const Vec3& v : m) n.x.push_back((v - n.mean) / n.scale);
  return n;
}

// |x - c|^2 = r^2 as 2 c.x + (r^2 - |c|^2) = |x|^2, least squares. False when the
// samples do not span three dimensions.
bool fit_sphere(const Normalised& n, Vec3* c, double* r) {
  Eigen::MatrixXd d(n.x.size(), 4);
  Eigen::VectorXd rhs(n.x.size());
  for (std::size_t i = 0; i < n.x.size(); ++i) {
    const Vec3& x = n.x[i];
    d.row(static_cast<Eigen::Index>(i)) << 2 * x.x(), 2 * x.y(), 2 * x.z(), 1.0;
    rhs[static_cast<Eigen::Index>(i)] = x.squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(d, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (!(sv[3] > 1e-6 * sv[0])) return false;
  const Eigen::Vector4d s = svd.solve(rhs);
  *c = s.head<3>();
  const double r2 = s[3] + c->squaredNorm();
  if (!(r2 > 0.0)) return false;
  *r = std::sqrt(r2);
  return true;
}

// The general quadric x^T M x + 2 q.x + d = 0 through the samples; as (x - c)^T A (x - c)
// = 1 when it is an ellipsoid. Empty with *why otherwise.
bool fit_ellipsoid(const Normalised& n, Vec3* c, Mat3* a, std::string* why) {
  Eigen::MatrixXd d(n.x.size(), 10);
  for (std::size_t i = 0; i < n.x.size(); ++i) {
    const Vec3& x = n.x[i];
    d.row(static_cast<Eigen::Index>(i)) << x.x() * x.x(), x.y() * x.y(), x.z() * x.z(),
        2 * x.x() * x.y(), 2 * x.x() * x.z(), 2 * x.y() * x.z(), 2 * x.x(), 2 * x.y(), 2 * x.z(),
        1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(d, Eigen::ComputeThinV);
  const Eigen::VectorXd v = svd.matrixV().col(9);  // least algebraic residual, |v| = 1
  Mat3 m;
  m << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  const Vec3 q(v[6], v[7], v[8]);
  const Eigen::SelfAdjointEigenSolver<Mat3> es(m);
  const Vec3& ev = es.eigenvalues();
  char buf[200];
  if (!(ev[0] * ev[2] > 0.0)) {
    std::snprintf(buf, sizeof buf,
                  "the samples do not lie on an ellipsoid (the fitted quadric's axes have "
                  "eigenvalues %.3g, %.3g, %.3g of mixed sign)",
                  ev[0], ev[1], ev[2]);
    *why = buf;
    return false;
  }
  *c = -m.ldlt().solve(q);
  const double k = c->dot(m * *c) - v[9];
  *a = m / k;
  if (!(ev[0] / k > 0.0)) {
    *why = "the samples do not lie on an ellipsoid (the fitted quadric is empty)";
    return false;
  }
  return true;
}

// W = R A^(1/2), R = det(A)^(-1/6).
void soft_iron_from_shape(const Mat3& a, Mat3* w, double* r) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(a);
  const Vec3& ev = es.eigenvalues();
  *r = std::pow(ev.prod(), -1.0 / 6.0);
  const Mat3 s =
      *r * es.eigenvectors() * ev.cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  *w = 0.5 * (s + s.transpose());  // symmetric to the last bit
}

// The sphere through the samples, with its coverage and residual; false when the samples
// do not vary in three dimensions.
bool sphere_of(const std::vector<Vec3>& field_uT, const Normalised& n, MagSphere* out) {
  Vec3 c;
  double r = 0.0;
  if (!(n.scale > 1e-9 * (1.0 + n.mean.norm())) || !fit_sphere(n, &c, &r)) return false;
  out->centre_uT = n.mean + n.scale * c;
  out->radius_uT = n.scale * r;
  MagCal cal;
  cal.offset_uT = out->centre_uT;
  out->coverage = mag_coverage(field_uT, cal);
  double ss = 0.0;
  for (const Vec3& m : field_uT) {
    const double e = (m - out->centre_uT).norm() - out->radius_uT;
    ss += e * e;
  }
  out->rms_uT = std::sqrt(ss / static_cast<double>(field_uT.size()));
  return true;
}

bool all_finite(const std::vector<Vec3>& field_uT) {
  return std::all_of(field_uT.begin(), field_uT.end(), [](const Vec3& m) { return m.allFinite(); });
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", fraction * 100.0);
  return buf;
}

}  // namespace

std::size_t mag_coverage_cell(const Vec3& direction) {
  const auto& p = lattice();
  std::size_t best = 0;
  double best_dot = -2.0;
  const Vec3 u = direction.normalized();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (const double d = u.dot(p[i]); d > best_dot) {
      best_dot = d;
      best = i;
    }
  return best;
}

double mag_coverage(const std::vector<Vec3>& field_uT, const MagCal& cal) {
  std::array<bool, kMagCoverageCells> seen{};
  for (const Vec3& m : field_uT) {
    const Vec3 u = apply_mag_cal(cal, m);
    if (u.norm() > 0.0) seen[mag_coverage_cell(u)] = true;
  }
  std::size_t n = 0;
  for (bool s : seen) n += s ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(kMagCoverageCells);
}

std::optional<MagSphere> fit_mag_sphere(const std::vector<Vec3>& field_uT) {
  MagSphere sphere;
  if (field_uT.size() < 4 || !all_finite(field_uT) ||
      !sphere_of(field_uT, normalise(field_uT), &sphere))
    return std::nullopt;
  return sphere;
}

const char* mag_model_name(MagModel m) {
  return m == MagModel::ellipsoid ? "ellipsoid (hard and soft iron)" : "sphere (hard iron only)";
}

std::optional<MagFitResult> fit_mag(const std::vector<Vec3>& field_uT, const MagFitParams& p,
                                    std::string* error) {
  char buf[320];
  if (field_uT.size() < p.min_samples) {
    std::snprintf(buf, sizeof buf, "%zu field samples, the fit needs at least %zu", field_uT.size(),
                  p.min_samples);
    *error = buf;
    return std::nullopt;
  }
  if (!all_finite(field_uT)) {
    *error = "a field sample is not finite";
    return std::nullopt;
  }
  const Normalised n = normalise(field_uT);
  MagSphere sphere;
  if (!sphere_of(field_uT, n, &sphere)) {
    *error = "the field does not vary in three dimensions: turn the board through all orientations";
    return std::nullopt;
  }
  MagFitResult fit;
  fit.samples = field_uT.size();
  fit.cal.offset_uT = sphere.centre_uT;
  const double sphere_coverage = sphere.coverage;
  if (sphere_coverage < p.sphere_coverage_min) {
    std::snprintf(buf, sizeof buf,
                  "coverage %s of the sphere of directions, the fit needs %s (hard iron) or %s "
                  "(hard and soft iron): turn the board through all orientations, not about "
                  "one axis",
                  percent(sphere_coverage).c_str(), percent(p.sphere_coverage_min).c_str(),
                  percent(p.ellipsoid_coverage_min).c_str());
    *error = buf;
    return std::nullopt;
  }
  double radius_uT = sphere.radius_uT;
  if (sphere_coverage >= p.ellipsoid_coverage_min) {
    Vec3 c;
    Mat3 a;
    std::string why;
    if (!fit_ellipsoid(n, &c, &a, &why)) {
      *error = why;
      return std::nullopt;
    }
    fit.cal.offset_uT = n.mean + n.scale * c;
    soft_iron_from_shape(a / (n.scale * n.scale), &fit.cal.soft_iron, &radius_uT);
  } else {
    fit.model = MagModel::sphere;
    fit.sphere_reason = "coverage " + percent(sphere_coverage) + " is below the " +
                        percent(p.ellipsoid_coverage_min) +
                        " that determines the soft iron: hard iron only";
  }
  double ss = 0.0;
  for (const Vec3& m : field_uT) {
    const double e = apply_mag_cal(fit.cal, m).norm() - radius_uT;
    ss += e * e;
    fit.residual_max_uT = std::max(fit.residual_max_uT, std::fabs(e));
  }
  const double rms = std::sqrt(ss / static_cast<double>(field_uT.size()));
  fit.cal.field_uT = radius_uT;
  fit.cal.residual_uT = rms;
  fit.coverage = mag_coverage(field_uT, fit.cal);
  if (const auto v = find_implausible_mag_cal(fit.cal)) {
    char idx[32] = "";
    if (v->key == "soft_iron" && v->index >= 0)
      std::snprintf(idx, sizeof idx, "[%d][%d] %.6g", v->index / 3, v->index % 3, v->value);
    else if (v->index >= 0)
      std::snprintf(idx, sizeof idx, "[%d] %.6g", v->index, v->value);
    *error = std::string("the ") + (fit.model == MagModel::ellipsoid ? "ellipsoid" : "sphere") +
             " fit is implausible: " + v->key + idx + " " + v->rule +
             " (a disturbed recording, or a sensor to check)";
    return std::nullopt;
  }
  if (!(rms <= p.residual_rel_max * radius_uT)) {
    std::snprintf(buf, sizeof buf,
                  "residual rms %.3g uT is %.1f %% of the field radius %.3g uT, beyond %.0f %%: "
                  "the field changed during the recording (a magnet, steel moving near) or "
                  "the %s does not fit",
                  rms, 100.0 * rms / radius_uT, radius_uT, 100.0 * p.residual_rel_max,
                  fit.model == MagModel::ellipsoid ? "ellipsoid" : "sphere");
    *error = buf;
    return std::nullopt;
  }
  if (!p.any_field && !(radius_uT >= p.field_min_uT && radius_uT <= p.field_max_uT)) {
    std::snprintf(buf, sizeof buf,
                  "the field radius %.3g uT is not the Earth's (22 to 67 uT; %g to %g "
                  "accepted): a recording in another unit, near a magnet, or of a field that "
                  "is not the Earth's (then say so with --any-field)",
                  radius_uT, p.field_min_uT, p.field_max_uT);
    *error = buf;
    return std::nullopt;
  }
  return fit;
}

std::string mag_fit_report(const MagFitResult& fit) {
  char buf[256];
  std::string o;
  std::snprintf(buf, sizeof buf, "samples %zu, coverage %s of the sphere (%zu cells)\n",
                fit.samples, percent(fit.coverage).c_str(), kMagCoverageCells);
  o += buf;
  const Vec3& b = fit.cal.offset_uT;
  std::snprintf(buf, sizeof buf, "offset  x %+9.3f uT  y %+9.3f uT  z %+9.3f uT\n", b.x(), b.y(),
                b.z());
  o += buf;
  const Mat3& w = fit.cal.soft_iron;
  for (int r = 0; r < 3; ++r) {
    std::snprintf(buf, sizeof buf, "%s %9.5f %9.5f %9.5f\n", r ? "         " : "soft_iron", w(r, 0),
                  w(r, 1), w(r, 2));
    o += buf;
  }
  std::snprintf(buf, sizeof buf,
                "field radius %.3f uT, residual rms %.3f uT (%.2f %%), max %.3f uT\n",
                fit.cal.field_uT.value_or(0.0), fit.cal.residual_uT.value_or(0.0),
                100.0 * fit.cal.residual_uT.value_or(0.0) / fit.cal.field_uT.value_or(1.0),
                fit.residual_max_uT);
  o += buf;
  o += std::string("model: ") + mag_model_name(fit.model) +
       (fit.sphere_reason.empty() ? "" : " (" + fit.sphere_reason + ")") + "\n";
  return o;
}

}  // namespace att::calib
