// Everything a calibration run is told: initial values and which parameters are free, the
// plate, the outlier gate, the paper's clipping and reduction, and the solver's settings.
// The JSON form is the `lpcal-config/1` file (docs/formats.md); every field has the paper's
// default, so a configuration may leave out any section.
#ifndef LPCAL_SOLVER_CALIBRATION_OPTIONS_H_
#define LPCAL_SOLVER_CALIBRATION_OPTIONS_H_

#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/plate.h"

namespace lpcal {

// The paper's outlier gate (eq. 17): a point counts when |e| < min(max_dz, max_dzf * DEV).
// Used for the reported DEV (exact plate), iterated with DEV to a fixed point.
struct GateOptions {
  double max_dz_mm = 1.0;
  double max_dzf = 5.0;
};

// The paper's clipping: profiles dropped at the start and end of every scan, columns at the
// left and right of every profile.
struct ClipOptions {
  int first_profiles = 0;
  int last_profiles = 0;
  int left_columns = 0;
  int right_columns = 0;
};

// The paper's reduction: every dN-th column of a profile, every dM-th profile of a scan.
struct ReductionOptions {
  int dN = 1;
  int dM = 1;
};

// Levenberg-Marquardt on the smooth plate, in stages of decreasing blend width.
struct LmOptions {
  // Blend width b of the smooth plate (model/plate.h) per stage, wide to fine. Wide stages
  // let points that straddle a groove edge pull the fit without stalling on the kink; the
  // last stage's b/4 bias touches only a band of ~b/1.33 mm at each edge.
  std::vector<double> blend_schedule_mm = {1.0, 0.3, 0.005};
  // Per stage, every n-th profile is used (missing entries: 1). The wide stages only bring
  // the fit into the basin of the minimum, which a subset of the profiles locates as well;
  // the final stages always use every point. A stride is reduced to 1 when it would leave
  // fewer than 4 profiles per parameter.
  std::vector<int> stage_profile_stride = {16, 4, 1};
  // Coarse stages before the blend stages: the box-blurred plate (model/plate.h) with these
  // half-widths, on every blur_profile_stride-th profile, intrinsics held (the coarse surface
  // has the wrong depth profile, the intrinsics must not adapt to it). The first, at half the
  // pitch, sees only the central grooves and so cannot lock onto a neighbouring groove; it
  // brings hand-eye starts 13 mm off (Table A1 + 7.5 mm) into the basin of the smooth stages.
  // (A second coarse stage at 4-6 mm, intrinsics still at Table A1, was measured to hurt: it
  // pulled corner starts into a 24 deg-off minimum.) Empty: none.
  std::vector<double> blur_schedule_mm = {12.5};
  int blur_profile_stride = 16;
  // Huber loss on every residual; scale <= 0 means automatic: huber_auto_factor times the
  // robust sigma (1.4826 * median |e|) of the residuals at the start of each stage, but at
  // least huber_min_scale_mm. With Gaussian detection noise 3 sigma leaves >99 % of points in
  // the quadratic zone (efficiency close to least squares) while gross outliers count linearly.
  std::string loss = "huber";  // "huber" or "none"
  // The final stage minimizes the squares of the residuals that the gate (eq. 17) accepts at
  // its start, i.e. the reported DEV itself, instead of the Huber cost.
  bool final_stage_gated = true;
  double huber_scale_mm = 0.0;
  double huber_auto_factor = 3.0;
  double huber_min_scale_mm = 0.02;
  int max_iterations_per_stage = 100;
  // Relative cost change that ends the final stage. 1e-9 of the cost is, at 4 M points and the
  // paper's noise, a parameter step of ~0.03 standard deviations: converged for any use.
  double function_tolerance = 1e-9;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-14;
  double early_stage_function_tolerance = 1e-6;
  double coarse_stage_function_tolerance = 1e-4;  // the blurred stages only find the basin
  // Ceres' linear solver (ceres::LinearSolverType names). DENSE_NORMAL_CHOLESKY measured
  // fastest here (docs/validation.md); CGNR needs no dense Jacobian (less memory).
  std::string linear_solver = "DENSE_NORMAL_CHOLESKY";
  int threads = 0;                  // 0: all cores
  bool dev_every_iteration = true;  // exact DEV in the per-iteration log (one extra pass)
};

struct CalibrationOptions {
  ParamVector values = DefaultParamValues();  // initial (or fixed) values
  ParamFlags optimize = DefaultOptimizeFlags();
  ParamVector weight{};  // the paper's eq. 15 weights (used by Powell)
  ParamVector ri{};      // the paper's eq. 16 randomization intervals
  PlateGeometry plate;
  GateOptions gate;
  ClipOptions clip;
  ReductionOptions reduction;
  std::string method = "lm";  // "powell" (the paper's method) is reserved, not yet available
  LmOptions lm;
  double dev_max_mm = 0.11;  // the paper's DEV_max: above it, the service warning

  CalibrationOptions();
  // Empty if usable; else every problem, separated by "; ". `require_free`: at least one
  // parameter must be marked optimize (a calibration needs it; applying one does not).
  std::string Check(bool require_free = true) const;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CALIBRATION_OPTIONS_H_
