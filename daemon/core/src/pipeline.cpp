#include "attitude/pipeline.hpp"

#include <cmath>
#include <utility>

namespace att {

Pipeline::Pipeline(const PipelineParams& params) : params_(params), filter_(params.filter) {}

void Pipeline::reload(const PipelineParams& params) {
  params_ = params;
  filter_.set_params(params.filter);
}

void Pipeline::swap_params(PipelineParams& params) {
  std::swap(params_, params);
  filter_.set_params(params_.filter);
}

PipelineOutput Pipeline::step(const ImuSample& chip) {
  PipelineOutput out;
  out.t_s = chip.t_s;
  out.temp_c = chip.temp_c;

  // 1. Temperature compensation on the chip axes (the calibration was recorded there).
  std::uint32_t flags = 0;
  Vec3 gyro_chip = chip.gyro_dps;
  if (params_.tempcal.any() && std::isfinite(chip.temp_c)) {
    const CompensationResult c = compensate(params_.tempcal, chip.gyro_dps, chip.temp_c);
    gyro_chip = c.gyro_dps;
    if (c.clamped) flags |= kFlagTempClamped;
  }
  if (!params_.tempcal.any()) flags |= kFlagNoTempcal;
  if (params_.tempcal_invalid) flags |= kFlagTempcalInvalid;
  out.gyro_chip_comp_dps = gyro_chip;

  // 2. Per-axis signs, then mounting: chip frame -> body frame.
  ImuSample body = chip;
  body.gyro_dps = params_.mounting.apply(gyro_chip.cwiseProduct(params_.gyro_sign));
  body.accel_g = params_.mounting.apply(chip.accel_g.cwiseProduct(params_.accel_sign));
  out.accel_body_g = body.accel_g;

  // 3. Filter.
  out.att = filter_.update(body);
  flags |= out.att.flags;
  out.flags = flags;
  out.accepted = out.att.reject == Reject::none;

  if (out.accepted) {
    ++counters_.accepted;
    if (flags & kFlagAccelRejected) ++counters_.accel_rejected;
    if (flags & kFlagTempClamped) ++counters_.temp_clamped;
  } else if (out.att.reject == Reject::non_finite) {
    ++counters_.rejected_non_finite;
  } else {
    ++counters_.rejected_dt;
  }
  return out;
}

}  // namespace att
