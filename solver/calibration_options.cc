#include "solver/calibration_options.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace lpcal {

CalibrationOptions::CalibrationOptions() {
  for (int i = 0; i < kNumParams; ++i) {
    weight[i] = ParamTable()[i].weight;
    ri[i] = ParamTable()[i].ri;
  }
}

std::string UncertaintyOptions::Check() const {
  std::ostringstream err;
  if (!(u_robot_mm >= 0.0) || !(u_robot_deg >= 0.0) || !(u_jitter_mm >= 0.0))
    err << "uncertainty: u_robot_mm, u_robot_deg and u_jitter_mm must be >= 0; ";
  if (!(u_plate_pitch_mm >= 0.0) || !(u_plate_depth_mm >= 0.0) || !(u_plate_flatness_mm >= 0.0) ||
      !std::isfinite(u_plate_pitch_mm) || !std::isfinite(u_plate_depth_mm) ||
      !std::isfinite(u_plate_flatness_mm))
    err << "uncertainty: u_plate_pitch_mm, u_plate_depth_mm and u_plate_flatness_mm must be "
           "finite and >= 0; ";
  if (!(svd_threshold > 0.0 && svd_threshold < weak_threshold && weak_threshold < 1.0))
    err << "uncertainty: 0 < svd_threshold < weak_threshold < 1 is needed; ";
  if (!(correlation_threshold > 0.0 && correlation_threshold < 1.0))
    err << "uncertainty.correlation_threshold must lie in (0, 1); ";
  if (!(arm_errors.joint_offset_deg >= 0.0) || !(arm_errors.link_mm >= 0.0) ||
      !(arm_errors.twist_deg >= 0.0) || !(arm_errors.joint_noise_deg >= 0.0) ||
      !std::isfinite(arm_errors.joint_offset_deg + arm_errors.link_mm + arm_errors.twist_deg +
                     arm_errors.joint_noise_deg))
    err << "uncertainty.arm: u_joint_offset_deg, u_link_mm, u_twist_deg and u_joint_noise_deg "
           "must be finite and >= 0; ";
  for (const DhJoint& j : arm) {
    if (!std::isfinite(j.a_mm + j.alpha_deg + j.d_mm + j.offset_deg)) {
      err << "uncertainty.arm.dh: every number must be finite; ";
      break;
    }
  }
  for (double b : arm_branch) {
    if (!std::isfinite(b)) {
      err << "uncertainty.arm.branch_deg: every angle must be finite; ";
      break;
    }
  }
  if (!std::isfinite(u_u_px) || !std::isfinite(u_v_px))
    err << "uncertainty: u_u_px and u_v_px must be finite; ";
  return err.str();
}

std::string CalibrationOptions::Check(bool require_free) const {
  std::ostringstream err;
  for (int i = 0; i < kNumParams; ++i) {
    if (!std::isfinite(values[i])) err << "parameter " << ParamName(i) << " is not finite; ";
    if (!(weight[i] > 0.0)) err << "parameter " << ParamName(i) << ": weight must be > 0; ";
    if (!(ri[i] >= 0.0)) err << "parameter " << ParamName(i) << ": ri must be >= 0; ";
    if (!(stated_u[i] >= 0.0) || !std::isfinite(stated_u[i])) {
      err << "parameter " << ParamName(i) << ": u must be finite and >= 0; ";
    } else if (stated_u[i] > 0.0 && optimize[i]) {
      err << "parameter " << ParamName(i)
          << ": u is stated, but the parameter is free: u is the uncertainty of a fixed value "
             "(its std comes from the fit); ";
    }
  }
  if (!(values[kF] > 0.0)) err << "f must be > 0 mm (is " << values[kF] << "); ";
  if (!(values[kL] > 0.0)) err << "L must be > 0 mm (is " << values[kL] << "); ";
  if (!(values[kAlpha] > 0.0 && values[kAlpha] < 90.0)) {
    err << "alpha must lie in (0, 90) deg (is " << values[kAlpha] << "); ";
  }
  if (!(values[kDU] > 0.0) || !(values[kDV] > 0.0)) err << "dU and dV must be > 0 mm; ";
  // Unit mistakes, each with its hint: values no profilometer or robot cell can have.
  if (values[kF] > 0.0 && values[kF] < 0.5) {
    err << "f = " << values[kF] << " mm is below any lens's focal length: is it in metres? f is "
        << "in millimetres (x 1000); ";
  }
  if (values[kL] > 0.0 && values[kL] < 0.5) {
    err << "L = " << values[kL] << " mm is below any profilometer's lens-to-laser distance: "
        << "is it in metres? L is in millimetres (x 1000); ";
  }
  if (values[kAlpha] > 0.0 && values[kAlpha] < 2.0) {
    err << "alpha = " << values[kAlpha] << " deg is below any triangulation angle: is it in "
        << "radians? alpha is in degrees (x 57.29578); ";
  }
  if (values[kDU] > 0.1 || values[kDV] > 0.1) {
    err << "dU, dV = " << values[kDU] << ", " << values[kDV] << " mm is larger than any camera "
        << "pixel: are they in micrometres? the pixel pitch is in millimetres (/ 1000); ";
  }
  for (int i = 0; i < kNumParams; ++i) {
    const std::string unit = ParamTable()[i].unit;
    if (unit == "deg" && std::abs(values[i]) > 360.0) {
      err << "parameter " << ParamName(i) << " = " << values[i]
          << " deg is beyond +-360: angles are in degrees; ";
    }
    if (unit == "mm" && std::abs(values[i]) > 1e4) {
      err << "parameter " << ParamName(i) << " = " << values[i]
          << " mm is beyond 10 m: lengths are in millimetres; ";
    }
  }
  // An automatic start is a starting value: the pose it finds must be free to be fitted.
  const std::pair<StartSource, int> starts[] = {{hand_eye_start, kHandEyeOffset},
                                                {plate_start, kPlateOffset}};
  for (const auto& [source, offset] : starts) {
    if (source != StartSource::kAuto) continue;
    for (int i = offset; i < offset + kPoseSize; ++i) {
      if (!optimize[i]) {
        err << "parameter " << ParamName(i) << " is \"auto\" but not optimized: an automatic "
            << "start is only a starting value, so the six parameters of its pose must be "
               "free; ";
        break;
      }
    }
  }
  bool any_free = false;
  for (bool b : optimize) any_free = any_free || b;
  if (require_free && !any_free) err << "no parameter is marked optimize: nothing to calibrate; ";
  const std::string plate_error = plate.Check();
  if (!plate_error.empty()) err << plate_error;
  if (!(gate.max_dz_mm > 0.0) || !(gate.max_dzf > 0.0))
    err << "gate: max_dz_mm and max_dzf must be > 0; ";
  if (!(gate.max_rejected_fraction > 0.0 && gate.max_rejected_fraction <= 1.0))
    err << "gate.max_rejected_fraction must be in (0, 1]; ";
  if (clip.first_profiles < 0 || clip.last_profiles < 0 || clip.left_columns < 0 ||
      clip.right_columns < 0) {
    err << "clipping: counts must be >= 0; ";
  }
  if (reduction.dN < 1 || reduction.dM < 1) err << "reduction: dN and dM must be >= 1; ";
  err << powell.search.Check();
  err << uncertainty.Check();
  if (powell.max_iterations < 1) err << "solver.powell.max_iterations must be >= 1; ";
  if (!(powell.dev_tolerance > 0.0)) err << "solver.powell.dev_tolerance must be > 0; ";
  if (!(powell.max_dz_mm > 0.0)) err << "solver.powell.max_dz_mm must be > 0; ";
  if (!(powell.coarse_blur_mm >= 0.0 && powell.coarse_blur_mm <= 0.5 * plate.pitch))
    err << "solver.powell.coarse_blur_mm must lie in [0, pitch/2]; ";
  if (powell.seed < 0) err << "solver.powell.seed must be >= 0; ";
  if (lm.blend_schedule_mm.empty()) err << "solver.blend_schedule_mm is empty; ";
  for (double b : lm.blend_schedule_mm) {
    if (!(b > 0.0 && b <= kMaxBlendMm)) {
      err << "solver.blend_schedule_mm: every width must lie in (0, " << kMaxBlendMm << "] mm; ";
      break;
    }
  }
  for (int stride : lm.stage_profile_stride) {
    if (stride < 1) {
      err << "solver.stage_profile_stride: every stride must be >= 1; ";
      break;
    }
  }
  if (!lm.stage_profile_stride.empty() && lm.stage_profile_stride.back() != 1 &&
      lm.stage_profile_stride.size() >= lm.blend_schedule_mm.size()) {
    err << "solver.stage_profile_stride: the final stage must use every profile (stride 1); ";
  }
  for (double b : lm.blur_schedule_mm) {
    if (!(b > 0.0 && b <= 0.5 * plate.pitch)) {
      err << "solver.blur_schedule_mm: every half-width must lie in (0, pitch/2]; ";
      break;
    }
  }
  if (lm.min_stage_points < 1) err << "solver.min_stage_points must be >= 1; ";
  if (lm.max_stage_points < 1) err << "solver.max_stage_points must be >= 1; ";
  if (lm.blur_profile_stride < 1) err << "solver.blur_profile_stride must be >= 1; ";
  if (!(lm.huber_auto_factor > 0.0) || !(lm.huber_min_scale_mm > 0.0) ||
      !(lm.huber_scale_mm >= 0.0)) {
    err << "solver: Huber scale settings must be positive; ";
  }
  if (!(lm.cauchy_auto_factor > 0.0) || !(lm.cauchy_scale_mm >= 0.0)) {
    err << "solver: Cauchy scale settings must be positive; ";
  }
  if (lm.final_stage_loss == LossType::kCauchy) {
    err << "solver.final_stage_loss must be \"huber\" or \"none\" (is \"cauchy\": the final "
           "stage's covariance is Huber's; Cauchy serves the stages before it, solver.loss); ";
  }
  if (lm.max_iterations_per_stage < 1) err << "solver.max_iterations_per_stage must be >= 1; ";
  if (lm.max_pitch_shift_reruns < 0) err << "solver.max_pitch_shift_reruns must be >= 0; ";
  if (!(lm.gauge_threshold >= 0.0 && lm.gauge_threshold < 1.0)) {
    err << "solver.gauge_threshold must be in [0, 1) (a relative singular value; 0: none held); ";
  }
  if (!(lm.function_tolerance > 0.0) || !(lm.parameter_tolerance > 0.0) ||
      !(lm.gradient_tolerance > 0.0) || !(lm.early_stage_function_tolerance > 0.0) ||
      !(lm.stage_before_final_function_tolerance > 0.0) ||
      !(lm.coarse_stage_function_tolerance > 0.0)) {
    err << "solver tolerances must be > 0; ";
  }
  // Below 1e-3 the check at the solution could not resolve it (its floor ~1e-4 std:
  // solver/covariance.h, FinalStageRows) and every fit would be solved twice.
  if (!(lm.final_step_tolerance_std == 0.0 ||
        (lm.final_step_tolerance_std >= 1e-3 && lm.final_step_tolerance_std < 1.0))) {
    err << "solver.final_step_tolerance_std must be 0 (off) or in [0.001, 1) (std); ";
  }
  if (lm.threads < 0) err << "solver.threads must be >= 0; ";
  if (!(dev_max_mm > 0.0)) err << "dev_max_mm must be > 0; ";
  return err.str();
}

}  // namespace lpcal
