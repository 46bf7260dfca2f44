// SPDX-License-Identifier: MIT
#pragma once
// Magnetometer hard- and soft-iron calibration, pure: field samples (MPU-6050 chip frame,
// µT) taken while the board turns through all orientations in, the [mag] calibration
// out. No files, sockets or clocks: `attitudectl mag-fit` feeds it a recording.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "attitude/mag_cal.hpp"
#include "attitude/types.hpp"

namespace att::calib {

// The sphere of directions is cut into kMagCoverageCells cells of nearly equal area: the
// Voronoi cells of a Fibonacci lattice of as many points (each about 0.36 rad across).
inline constexpr std::size_t kMagCoverageCells = 100;
// The cell a direction (any nonzero vector) falls in, 0..kMagCoverageCells-1.
std::size_t mag_coverage_cell(const Vec3& direction);
// The fraction of the cells that the directions of the corrected fields W (m - b) occupy.
double mag_coverage(const std::vector<Vec3>& field_uT, const MagCal& cal);

// The sphere |m - b| = R through the field samples (hard iron only) and the coverage of
// the directions about its centre: the measure fit_mag() chooses its model by, and the
// progress of a guided calibration.
struct MagSphere {
  Vec3 centre_uT = Vec3::Zero();  // b, µT
  double radius_uT = 0.0;         // R, µT
  double rms_uT = 0.0;            // rms of |m - b| - R, µT
  double coverage = 0.0;          // of the directions m - b, 0..1
};
// Nullopt with fewer than 4 samples, a sample that is not finite or a field that does
// not vary in three dimensions.
std::optional<MagSphere> fit_mag_sphere(const std::vector<Vec3>& field_uT);

struct MagFitParams {
  std::size_t min_samples = 100;  // well above the 9 unknowns, s.t. noise averages out
  // Coverage (the fraction of cells occupied, taken about the sphere fit's centre) needed
  // for each model. Turning about one axis traces a circle of directions, which crosses
  // at most 26 of the 100 cells; a hemisphere fills 58, a band within 30 deg of a great
  // circle 65; a turn through all orientations 80 to 100. So: the full ellipsoid (9
  // unknowns; its shape along an axis is fixed only when both ends are seen) needs more
  // than any hemisphere or band gives, the sphere (hard iron only, 4 unknowns) needs more
  // than one rotation axis gives.
  double ellipsoid_coverage_min = 0.70;
  double sphere_coverage_min = 0.35;
  // The rms of |W (m - b)| - R, relative to R. 3 % of a 50 µT field is 1.5 µT: up to
  // 4 deg of heading on the horizontal component (0.4 of the field at 65 deg of dip),
  // while the chips' noise (about 2 mG = 0.2 µT) is 0.4 %. More means the field changed
  // during the recording (a magnet, steel moving near) or the model does not fit.
  double residual_rel_max = 0.03;
  // The field radius R the fit finds must be the Earth's: its total intensity is 22 to
  // 67 µT over the surface (NOAA/BGS World Magnetic Model); half the least and twice the
  // most leave room for a chip's gain and the site, and refuse what no place on Earth
  // gives (a recording of a coil, of the wrong unit, of a chip that saturates). µT.
  double field_min_uT = 10.0;
  double field_max_uT = 140.0;
  bool any_field = false;  // the user says the field is not the Earth's: no radius check
};

enum class MagModel { ellipsoid, sphere };
const char* mag_model_name(MagModel m);  // "ellipsoid (hard and soft iron)", ...

struct MagFitResult {
  MagCal cal;  // offset_uT, soft_iron (identity for the sphere), field_uT, residual_uT
  MagModel model = MagModel::ellipsoid;
  std::string sphere_reason;     // why the ellipsoid was not kept (model sphere)
  std::size_t samples = 0;       // samples used
  double coverage = 0.0;         // of the corrected directions, 0..1
  double residual_max_uT = 0.0;  // largest | |W (m - b)| - R |, µT
};

// The ellipsoid (m - b)^T A (m - b) = 1 by linear least squares on the general quadric
// (10 coefficients, the direction of least algebraic residual by SVD) in coordinates
// centred on the samples' mean and scaled by their rms spread (which makes the SVD well
// conditioned whatever the offset); then b its centre and W = R A^(1/2), the symmetric
// square root, with R = det(A)^(-1/6) the geometric mean of the semi-axes: det W = 1, the
// correction keeps the ellipsoid's volume, and the corrected fields lie on the sphere of
// radius R (cal.field_uT), the local field as the chip's nominal gain reads it.
// When the coverage is below ellipsoid_coverage_min, the sphere |m - b| = R (hard iron
// only, W = I) by linear least squares in 4 unknowns instead (sphere_reason says so).
// Fails (nullopt, *error) with fewer than min_samples samples, a field that does not
// vary in three dimensions, coverage below sphere_coverage_min, a quadric that is not an
// ellipsoid, an implausible result (find_implausible_mag_cal), a residual beyond
// residual_rel_max, or a radius outside field_min_uT .. field_max_uT (unless any_field).
std::optional<MagFitResult> fit_mag(const std::vector<Vec3>& field_uT, const MagFitParams& p,
                                    std::string* error);

// Human summary: samples, coverage, b, W, R, the residual and the model kept.
std::string mag_fit_report(const MagFitResult& fit);

}  // namespace att::calib
