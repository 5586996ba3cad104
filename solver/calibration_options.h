// Everything a calibration run is told: initial values and which parameters are free, the
// plate, the outlier gate, the paper's clipping and reduction, and the solver's settings.
// The JSON form is the `lpcal-config/1` file (docs/formats.md); every field has the paper's
// default, so a configuration may leave out any section.
#ifndef LPCAL_SOLVER_CALIBRATION_OPTIONS_H_
#define LPCAL_SOLVER_CALIBRATION_OPTIONS_H_

#include <string>
#include <vector>

#include "model/arm.h"
#include "model/parameters.h"
#include "model/plate.h"
#include "solver/powell.h"
#include "solver/types.h"

namespace lpcal {

// The paper's outlier gate (eq. 17): a point counts when |e| < min(max_dz, max_dzf * DEV).
// Used for the reported DEV (exact plate), iterated with DEV to a fixed point.
struct GateOptions {
  double max_dz_mm = 1.0;
  double max_dzf = 5.0;
  // A fit whose final gate rejects more than this share of the points is not converged (exit
  // 1): a wrong minimum (the plate a pitch over left 12-26 % beyond the gate, issue 13's
  // measurements), or data that is not the plate. 0.25 is 2.5x the 10 % of gross outliers a
  // calibration must survive.
  double max_rejected_fraction = 0.25;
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

// The per-iteration log's DEV (dev_every_iteration) is over at most about this many points:
// 1/8 of a full-density calibration (4.2 M), so the log costs 1/8 of an exact-DEV pass per
// iteration; the DEV's relative std over 500,000 points is ~0.1 %, below its changes in a log.
constexpr size_t kLogDevPoints = 500000;

// Levenberg-Marquardt on the smooth plate, in stages of decreasing blend width.
struct LmOptions {
  // Blend width b of the smooth plate (model/plate.h) per stage, wide to fine. Wide stages
  // let points that straddle a groove edge pull the fit without stalling on the kink; the
  // last stage's b/4 bias touches only a band of ~b/1.33 mm at each edge.
  std::vector<double> blend_schedule_mm = {1.0, 0.3, 0.005};
  // Per stage, every n-th profile is used (missing entries: 1). The wide stages only bring
  // the fit into the basin of the minimum, which a subset of the profiles locates as well;
  // the final stages always use every point. A stride is lowered (down to 1) where it would
  // leave fewer than 4 profiles per parameter or fewer than min_stage_points points: on the
  // paper simulation at 64x32 (2,310 points) a stride of 2 sent every start into the
  // 26 deg-off minimum below, at 16x8 (34,020 points) a stride of 3 did not.
  std::vector<int> stage_profile_stride = {16, 4, 1};
  int min_stage_points = 10000;
  // A stage before the final one never takes more than this many points: its stride is
  // raised until it does (as far as the two floors above allow). Those stages only bring the
  // fit into the final stage's basin, which a few hundred thousand points locate as well as
  // millions: at full density (4.2 M points) the 0.3 mm stage on every 15th profile instead
  // of every 4th took 0.31 s instead of 1.10 s, and the final stage ended at the same
  // solution within 0.01 std (docs/benchmarks.md, "A leaner kernel, capped wide stages").
  // Below ~1.2 M points the strides above hold.
  int max_stage_points = 300000;
  // Coarse stages before the blend stages: the box-blurred plate (model/plate.h) with these
  // half-widths, on every blur_profile_stride-th profile, intrinsics held (the coarse surface
  // has the wrong depth profile, the intrinsics must not adapt to it). The first, at half the
  // pitch, sees only the central grooves and so cannot lock onto a neighbouring groove; it
  // brings hand-eye starts 13 mm off (Table A1 + 7.5 mm) into the basin of the smooth stages.
  // (A second coarse stage at 4-6 mm, intrinsics still at Table A1, was measured to hurt: it
  // pulled corner starts into a 24 deg-off minimum.) Empty: none.
  std::vector<double> blur_schedule_mm = {12.5};
  int blur_profile_stride = 16;
  // When the fit from the start fails (not converged, DEV above dev_max_mm or more than 5 %
  // gated out) and so does the automatic start's (fallback_to_auto_start, below; tried
  // first), it is run once more from the same start with the first coarse stage done
  // twice, first with the hand-eye rotation held (when it and the plate are free): the plate
  // and the hand-eye translation take up the plane before the rotation may move. The better
  // of the two (the truncated score of solver/pitch_shift.h) is the result; both are recorded
  // (solver.attempts). Measured on the paper simulation at 53 profiles, hand-eye and plate
  // starts +-30 deg / +-50 mm off: without the held stage the coarse fit of 3 of 6 starts
  // turned RZ_SZ 90 deg and the plate 80-90 deg (the line along the scan motion, every scan's
  // points on one line, which any plane holds) and ended there; with it 2 of the 3 reached
  // the truth. Not the first try: from Table A1 at 8 profiles per scan the held stage sent the
  // KUKA simulation of test/cli_test.sh to a wrong minimum that the plain plan avoids.
  bool retry_with_hand_eye_rotation_held = true;
  // The robust loss of the stages before the final one (solver/point_loss.h). Its scale c,
  // when the configured scale is <= 0, is automatic: the factor times the robust sigma
  // (1.4826 * median |e|) of the residuals at the start of each stage, but at least
  // huber_min_scale_mm (for either loss).
  // - "cauchy" (the default; cauchy_auto_factor 2.385 is the 95 % efficiency point under
  //   Gaussian noise): redescending, so gross outliers (a reflection, a second line: 1-10 %
  //   of the points tens of mm off) pull on the coarse and blend stages as c^2/e, not as c.
  //   Measured in docs/model.md ("Loss") and docs/benchmarks.md (the basin with outliers).
  // - "huber" (huber_auto_factor 3: > 99 % of Gaussian points in the quadratic zone): each
  //   outlier pulls with the constant force c; 10 % of them moved a coarse stage.
  LossType loss = LossType::kCauchy;
  // The final stage's loss (solver/point_loss.h): "huber" (the design's: a Huber loss in
  // place of the paper's hard gate; its scale huber_scale_mm, or when that is <= 0
  // huber_auto_factor times the robust sigma at the stage's start) or "none" (plain squares).
  // Cauchy is not offered here: the covariance (solver/covariance.h) is Huber's sandwich.
  LossType final_stage_loss = LossType::kHuber;
  // true: the final stage instead minimizes the squares of the residuals that the gate (eq. 17)
  // accepts at its start: with the height form the reported DEV itself, with the detection
  // form its d ~ e (solver/profile_cost.h). A gross outlier then does not pull at all (under
  // Huber with the constant force c); the cost jumps where a point crosses the gate.
  // Measured both ways in docs/model.md ("Loss").
  bool final_stage_gated = false;
  // The final stage's residual (solver/profile_cost.h): "detection", the deviation along the
  // detected row v where the noise is, in mm (no errors-in-variables bias: with "height"
  // detection noise of 0.3 px pulled f and L 4-5 std high on a detection-only simulation), or
  // "height", e = Ref - Z_R at the detected v (the paper's objective; the earlier stages use it).
  ResidualForm final_stage_residual = ResidualForm::kDetection;
  double huber_scale_mm = 0.0;
  double huber_auto_factor = 3.0;
  double huber_min_scale_mm = 0.02;
  double cauchy_scale_mm = 0.0;
  double cauchy_auto_factor = 2.385;
  int max_iterations_per_stage = 100;
  // Relative cost change that ends the final stage (and the whole stage where the closing
  // step is off). 1e-9 of the cost is, at 4 M points, a last step of sqrt(1e-9 N) ~ 0.06
  // noise-only std, a candidate Ceres then discards: measured 0.02-0.05 std left
  // (scripts/closing-check.py): converged for any use.
  double function_tolerance = 1e-9;
  // The final stage stops earlier, with a closing Gauss-Newton step, once the step left after
  // it is expected within this many of the parameters' noise-only std (Mahalanobis length;
  // solver/closing_step.h), and the result carries the step left at the solution. 0: off
  // (Ceres' function tolerance alone). Needs compress_jacobian.
  double final_step_tolerance_std = 0.1;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-14;
  double early_stage_function_tolerance = 1e-6;
  // The blend stage just before the final one: it only brings the final stage near its
  // optimum. 1e-4 of its cost at full density (280,734 points) is a step of a few of that
  // stage's std, against the ~190 noise-only std between its optimum and the final stage's
  // (another residual form and blend): the final stage took as many iterations from either,
  // and the stage 2 iterations fewer (docs/benchmarks.md).
  double stage_before_final_function_tolerance = 1e-4;
  double coarse_stage_function_tolerance = 1e-4;  // the blurred stages only find the basin
  // Ceres' linear solver (ceres::LinearSolverType names). DENSE_NORMAL_CHOLESKY measured
  // fastest here (docs/validation.md); CGNR needs no dense Jacobian (less memory).
  LinearSolver linear_solver = LinearSolver::kDenseNormalCholesky;
  int threads = 0;  // 0: all cores
  // The exact DEV in the per-iteration log, over the stage's profiles thinned to at most
  // ~kLogDevPoints points (every k-th of them; the DEV after each stage and the result's are
  // over every point).
  bool dev_every_iteration = true;
  // Each profile's residual block handed to Ceres compressed (solver/compressed_cost.h): the
  // same LM steps, a 19-row block per profile in place of ~650 rows.
  bool compress_jacobian = true;
  // After every blend stage, the plate's whole-pitch shifts are scored (solver/pitch_shift.h)
  // and a clearly better one is taken and the stage run again from it (at most
  // max_pitch_shift_reruns times in one solve). Needs X_BR, Y_BR and Z_BR free.
  bool pitch_shift_search = true;
  int max_pitch_shift_reruns = 4;
  // The gauge held inside the solve (solver/gauge.h): before the first stage that frees the
  // intrinsics, a direction whose singular value (unit columns) lies below gauge_threshold of
  // the largest has a parameter held at its start value; 0: none held. Measured on the paper's
  // cell with every parameter free (docs/model.md, "The gauge"): the held directions lay at
  // 2e-16 (exact) from Table A1's start and at 2.4e-6 and 2.3e-5 from a start with the
  // distortion already fitted (LM crawled along them without converging), the weakest
  // determined one (cU with the hand-eye translation) at 3.8e-3 to 4.5e-3, where LM converges
  // as usual; 3e-4 is the gap's geometric middle, 13x from either side.
  double gauge_threshold = 3e-4;
};

// The paper's optimizer (section 4.3, solver/powell_calibration.h): Powell's method on the
// merit DEV (exact plate, gate of eq. 17) over the free parameters divided by their weights
// (eq. 15), with random restarts within ±ri (eq. 16).
struct PowellCalibrationOptions {
  // The direction-set search. Its sweep tolerance is the paper's ΔDEV (0.02 %); unit steps in
  // the weighted parameters (1 mm, 0.1 deg, … per Table A1) make the initial bracket step 1
  // and the line tolerance 1e-3 (1 µm, 1e-4 deg) mean the same for every parameter.
  // max_step caps every line minimization at 10 units (10 mm, 1 deg, …): with the geometric
  // bracket growth uncapped, line searches from starts 5-8 deg off leapt into far basins (a
  // minimum with RY_SZ 22-37 deg off, the plate one or three pitches over), measured on the
  // paper simulation at 16x8; capped, the same starts kept RY_SZ right.
  PowellOptions search = [] {
    PowellOptions o;
    o.max_step = 10.0;
    return o;
  }();
  // Local minimizations in all (the first and the restarts). The paper's stop rule is met when
  // a restart changes the best DEV by less than dev_tolerance (relative) and the best DEV is
  // at most dev_max_mm; the limit reached first means the service warning. From starts
  // 5 deg / 7.5 mm off Table A1 the search can sit in a wrong minimum (DEV 2-4 mm) for 20
  // restarts before one jumps out (measured: 23 local minimizations, 70 s at 16x8), so the
  // limit is generous, as the paper's "many futile iterations" imply.
  int max_iterations = 100;
  double dev_tolerance = 2e-4;
  // maxDZ of eq. 17 in Powell's merit (and its restarts' comparisons); maxDZF is gate.max_dzf.
  // The paper's initial DEV of 2-6 mm (Figure 11) is over nearly every point, so its maxDZ was
  // well above that: with the 1 mm of the reported DEV's gate, a start 5 deg off sees only
  // the points that happen to lie within 1 mm, and the search was measured to stall there
  // (DEV 0.51 mm, 83 % rejected, on the paper simulation from Table A1).
  double max_dz_mm = 10.0;
  // A coarse start before the paper's search: Powell over the free pose parameters alone on
  // the plate blurred by this half-width (the device of LM's coarse stage, blur_schedule_mm),
  // then the paper's search on the exact plate from there. 0: the paper's method alone.
  double coarse_blur_mm = 12.5;
  int seed = 1;  // of the restarts' random numbers (eq. 16)
};

// What the uncertainty of a calibration is computed from (solver/covariance.h,
// solver/identifiability.h, solver/gum_budget.h).
struct UncertaintyOptions {
  bool enabled = true;
  // Which covariance the result's `std` is: "robot" (the robot's per-scan error counted, see
  // solver/covariance.h) or "independent" (every point an independent measurement).
  CovarianceType estimate = CovarianceType::kRobot;
  // The robot's stated accuracy, standard deviations per axis: a rigid error per scan
  // (translation, and rotation about the sensor's origin in base axes) and a translation
  // jitter per profile. Defaults: the paper's robot (docs/model.md).
  double u_robot_mm = 0.1;
  double u_robot_deg = 0.01;
  double u_jitter_mm = 0.02;
  // robot_model "arm": the robot's error through a 6-axis arm's kinematics instead
  // (solver/covariance.h): the arm's nominal DH table (model/arm.h; default GenericArm()), the
  // standard deviations of its errors (zero offsets, link lengths and twists once per cell,
  // joint noise per pose) and the inverse kinematics' branch. With it, the rigid terms above
  // default to 0 (io/config_io.cc): stated, they add to the arm's.
  RobotErrorModel robot_model = RobotErrorModel::kRigidPerScan;
  Arm arm = GenericArm();
  ArmErrors arm_errors;
  ArmBranch arm_branch = kGenericArmBranch;
  // The plate's manufacturing tolerances (standard uncertainties, type B; 0: exact): of the
  // groove pitch D (groove k at k D lies k u off) and of the grooves' depth (H and HC alike:
  // one cutter depth). Counted like a fixed parameter's stated u (solver/covariance.h).
  double u_plate_pitch_mm = 0.0;
  double u_plate_depth_mm = 0.0;
  // And of its top's flatness: the bow's standard uncertainty (model/plate.h: the centre
  // against the corners). A flatness tolerance t read as a bow anywhere within +-t: t / sqrt(3).
  double u_plate_flatness_mm = 0.0;
  // Singular values of the Jacobian with unit columns (solver/covariance.h) below
  // svd_threshold times the largest are treated as zero in the pseudo-inverse (their
  // directions reported as unobservable); below weak_threshold times the largest a direction
  // is reported as nearly unobservable. 7e-3, from the paper's set-up (simulated, 15 scans):
  // with every parameter free its three weakest directions are 0 (theta with the hand-eye
  // rotation), 2e-6 to 6e-5 (cV, Z_SZ, alpha) and 4.0e-3 to 4.1e-3 (cU, X_SZ, Y_SZ), the next
  // 1.2e-2 (40 profiles per scan) to 1.7e-2 (full density); with the paper's fixed set the
  // weakest is 1.7e-2. 7e-3 is the geometric middle of 4.1e-3 and 1.2e-2. The exactly null
  // direction comes out at ~2.5e-16 (the QR of J, solver/covariance.h), so 1e-8 is eight
  // orders above it and 200 x below the weakest real direction (2e-6).
  double svd_threshold = 1e-8;
  double weak_threshold = 7e-3;
  double correlation_threshold = 0.95;  // |rho| above: reported as a correlated pair
  // Detection uncertainties for the GUM budget (px); < 0: u_V from the data (section 5.4),
  // u_U the paper's 0.58 px.
  double u_u_px = 0.58;
  double u_v_px = -1.0;
  std::string Check() const;
};

struct CalibrationOptions {
  ParamVector values = DefaultParamValues();  // initial (or fixed) values
  ParamFlags optimize = DefaultOptimizeFlags();
  // Which optimize flags a configuration stated (io/config_io.h); the others are defaults,
  // which AdaptToPointForm (solver/data_checks.h) may change for the scans' kind.
  ParamFlags optimize_stated{};
  // Which values a configuration left out (io/config_io.h): those hold the table's default
  // (model/parameters.cc), except cU and cV, which then take the scans' image centre
  // ((W-1)/2, (H-1)/2; solver/data_checks.h, AdaptToScans). All false (a library caller's
  // values are taken as given) unless a configuration file was read.
  ParamFlags value_left_out{};
  // A fixed parameter's stated standard uncertainty ("u", same unit; type B): carried into
  // every free parameter's std through the fit's sensitivity to it and into the GUM budget
  // (solver/covariance.h, "Stated uncertainties"). 0: the value counts as exact. Only on
  // fixed parameters (Check()).
  ParamVector stated_u{};
  // "value": "auto" for the six hand-eye or the six plate-pose parameters (all six of a pose
  // or none): their values are then found from the data before the solve
  // (solver/auto_start.h) and `values` holds placeholders for them.
  StartSource hand_eye_start = StartSource::kGiven;
  StartSource plate_start = StartSource::kGiven;
  // A fit that fails badly (solver/start_attempts.h: not converged, more than 5 % gated out,
  // or DEV above twice DEV_max) is run once more, by either method, from the automatic start
  // (solver/auto_start.h) of the poses whose six parameters are free, and the best by the
  // truncated score is kept (solver.attempts). The start a user gave may then be anywhere: it
  // only chooses among the plate's exact twins.
  bool fallback_to_auto_start = true;
  ParamVector weight{};  // the paper's eq. 15 weights (used by Powell)
  ParamVector ri{};      // the paper's eq. 16 randomization intervals
  PlateGeometry plate;
  GateOptions gate;
  ClipOptions clip;
  ReductionOptions reduction;
  SolverMethod method = SolverMethod::kLm;  // Ceres, or the paper's method
  LmOptions lm;                             // lm.threads is used by both methods
  PowellCalibrationOptions powell;
  double dev_max_mm = 0.11;  // the paper's DEV_max: above it, the service warning
  UncertaintyOptions uncertainty;

  CalibrationOptions();
  // Empty if usable; else every problem, separated by "; ". `require_free`: at least one
  // parameter must be marked optimize (a calibration needs it; applying one does not).
  std::string Check(bool require_free = true) const;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CALIBRATION_OPTIONS_H_
