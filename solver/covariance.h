// Covariance of the calibrated parameters at the solution, from the final stage's residuals.
//
//   r_i(p)   the final stage's residuals: smooth plate of the last blend width, its residual
//            form (height or detection, solver/profile_cost.h; both in mm), with the final
//            stage's loss: the gate of eq. 17 (a point beyond it contributes neither residual
//            nor slope) or Huber's c (below); i = 1..N over the accepted points
//   J        dr/dp over the free parameters p (autodiff, ProfileCost); H = J^T J
//
// Huber in the final stage (solver/point_loss.h). The fit solves sum_i psi(r_i) J_i = 0 with
// psi(e) = e for |e| <= c and c sign(e) beyond, so psi' = 1 inside and 0 beyond: H = J^T J
// over the points inside (the accepted ones above), while each point beyond pulls with the
// constant force c whatever the parameters (an outlier's sign is its own, independent of the
// others'), so the estimate errs by -H^+ sum_beyond c_k sign(e_k) J_k more, of covariance
//   H^+ O H^+,   O = sum_beyond c_k^2 J_k^T J_k   (c_k: the point's scale, point_loss.h),
// added to both estimates below. (Under the gate such a point does not pull at all: with
// gross outliers the gated fit is the more exact, Huber's the smoother; docs/model.md, "Loss".)
//
// Square-root information. The accumulation keeps R, upper triangular with R^T R = J^T J,
// by Householder QR of J itself, profile by profile ([R; J_profile] -> R) and then over the
// scans in order; H = R^T R (per scan, from the same factor, with the robot's sums beside it:
// covariance.cc). Singular values taken as square roots of the eigenvalues of
// H cannot resolve below ~1e-8 of the largest (H's rounding floor is ~eps s_1^2), so an
// exactly null direction landed on either side of svd_threshold depending on the machine's
// floating point; QR is backward stable column by column, so the singular values of R N
// resolve an exact null direction to ~1e-15 of the largest (measured: docs/uncertainty.md).
//
// Singular values. Reported: those of J_x = J W, W the paper's weights (eq. 15). Rank and
// directions: those of J with unit columns, J_n = J N, N = diag(1 / |J_a|), so that a
// direction is weak only where columns are nearly dependent, not where a parameter's weight
// is small: R N = U diag(s_k) V^T (SVD, descending), H_n = N H N = V diag(s_k^2) V^T.
// A direction with s_k < svd_threshold * s_1 is null (unobservable): it is left out of the
// pseudo-inverse H^+ = N V diag(1 / s_k^2 over the kept k) V^T N and reported.
//
// Independent estimate (each point an independent measurement, as ceres::Covariance takes it):
//   C_ind = s^2 H^+,   s^2 = sum r_i^2 / (N - rank)
//
// Robot estimate. The robot's error is one rigid error per scan (eta_k: translation t and a
// rotation omega about the sensor's origin o_S, base axes; covariance U = diag(u_t^2 I,
// u_r^2 I)) plus a translation jitter per profile (u_j^2 I). A point's base position moves by
// delta = omega x (P_B - o_S) + t, so its residual by g . delta with g = dr/dP_B =
// -dr/d(X_BR, Y_BR, Z_BR): dr/dt = g, dr/domega = (P_B - o_S) x g. The least-squares
// estimator that ignores eta (lpcal's) then errs by dp = -H^+ J^T (J_eta eta + eps), whose
// covariance (linearized) is the sandwich
//   C_rob = sigma_v^2 H^+ H_s H^+ + H^+ B H^+,
//   B = sum_k (J^T J_eta,k) U (J^T J_eta,k)^T + u_j^2 sum_profiles (J^T G_j)(J^T G_j)^T,
//   H_s = sum_i s_i^2 J_i^T J_i,   s_i = dr_i/dv (mm per px, the detection form's scale),
// because the detection noise is in v: var r_i = sigma_v^2 s_i^2, and s_i varies 0.3-0.8 mm/px
// between flats and groove walls (so sigma^2 H^+ would weight every point alike; measured at
// full density, detection noise only: p2's std then 1.38 x its Monte Carlo spread). sigma_v^2
// (px^2) is the detection part of the residuals, from
//   E[r^T r] = sigma_v^2 (sum s_i^2 - tr(H^+ H_s)) + tr(U J_eta^T J_eta) - tr(H^+ B)
// (at least 5 % of s^2: see the code) — unless sigma_v was measured apart, from the second
// differences of the flat-top residuals along each profile (solver/detection_noise.h: blind
// to the robot's error by construction), over at least kMinNoiseTriplets of them; that
// measurement is then sigma_v, the one of the result (the GUM budget's u_V too). The budget
// above depends on the stated u_robot and on how far the realized robot errors of 15 scans
// fall from their expectation (~20 %). With no scales (sum s_i^2 = 0: sums built by hand)
// H_s = H and sum s_i^2 = N, i.e. sigma^2 H^+.
// This is what repeated calibrations under that robot show (tested against Monte Carlo);
// C_ind is several times smaller when the robot's error dominates.
//
// Arm model (uncertainty.robot_model "arm"). A 6-axis arm errs through its kinematics
// (model/arm.h): its DH parameters kappa (per joint the zero offset, a, d, alpha: 24) wrong
// once for the cell, shared by every scan, and its joints by noise n_j per pose. Profile j's
// flange then lies at FK_true(q_j + n_j) where the controller recorded FK(q_j), q_j the
// joints (the inverse kinematics of the recorded pose, along the scan from
// uncertainty.arm.branch_deg: JointsAlongPoses), so its rigid error, in the form above, is
//   eta_j = A_j [kappa; n_j],   A_j = d eta / d(kappa, q) at q_j (FlangeErrorJacobian)
// and with C_j = J^T J_eta over profile j's points and kappa, n per unit of their stated std,
//   B_arm = D D^T + sum_j (C_j A_qj)(C_j A_qj)^T,   D = sum_j C_j A_kappa,j (over every scan)
// in place of the rigid terms (which, stated beside it, add); tr(U J_eta^T J_eta) becomes
// sum_j tr(E_j A_j A_j^T), E_j = J_eta^T J_eta over profile j. The cell's error is one draw
// for every scan, so it does not average out over scans the way per-scan errors do: the std
// is then that of the true geometry (the cell's parameters in the true base frame), the
// arm's bias counted (docs/uncertainty.md, "Against a 6-axis arm").
//
// Stated uncertainties (type B). A fixed parameter q held at a value with standard
// uncertainty u_q ("u" in the configuration) moves the estimate: at the optimum
// J_p^T r(p, q) = 0, so to first order H_pp dp + H_pq dq = 0 and
//   dp = S dq,   S = -H_pp^+ H_pq   (H over every column: the fit's sensitivity to q),
//   C_stated = S U_q S^T,   U_q = diag(u_q^2),
// added to both C_ind and C_rob (the fixed value's error is independent of the noise and the
// robot's). C_stated and S are kept apart for the GUM budget (solver/gum_budget.h).
// The plate's tolerances (uncertainty.u_plate_pitch_mm, u_plate_depth_mm,
// u_plate_flatness_mm) are three more such columns: H_pg = J^T dr/dg over the accepted points,
// dr/dg by central differences of the residuals with the plate's pitch (or both groove depths, or
// its bow) moved by +-kPlateStepMm.
#ifndef LPCAL_SOLVER_COVARIANCE_H_
#define LPCAL_SOLVER_COVARIANCE_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/calibration_options.h"
#include "solver/detection_noise.h"
#include "solver/observations.h"
#include "solver/point_loss.h"
#include "solver/profile_cost.h"

namespace lpcal {

// A parameter whose component in a right singular vector reaches this carries that direction
// (identifiability.h lists them; a null direction leaves their std undetermined).
constexpr double kDirectionComponent = 0.1;

// Second differences below this leave sigma_v to the residual budget: the median's relative
// std is ~1.25 / sqrt(n), 4 % at 1000.
constexpr size_t kMinNoiseTriplets = 1000;

// The plate's tolerances as stated columns after the kNumParams parameters: 0 the pitch D,
// 1 the groove depth (H and HC together), 2 the top's bow (model/plate.h).
constexpr int kNumPlateTolerances = 3;
const char* PlateToleranceName(int g);  // "plate_pitch_mm", "plate_depth_mm", "plate_flatness_mm"
// The plate with tolerance g moved by delta (mm).
PlateGeometry PlateWithTolerance(const PlateGeometry& plate, int g, double delta);
// The central-difference step: 1 um, a fifth of the final blend width (5 um) and far above
// the residuals' rounding (~1e-13 mm, so ~1e-7 relative in the derivative).
constexpr double kPlateStepMm = 1e-3;

// The arm model's eta (the header) at joints q per unit of each arm error's stated std:
// FlangeErrorJacobian's columns times ArmErrorStd(options.arm_errors) (model/arm.h).
using ArmErrorMatrix = Eigen::Matrix<double, 6, kArmErrorParams, Eigen::RowMajor>;
ArmErrorMatrix ArmErrorPerStd(const UncertaintyOptions& options, const JointAngles& q,
                              const double origin_in_flange[3]);

// One scan's share of the sums, over its accepted points (what lpcal verify's residual test
// needs, solver/verify.h): eta the scan's rigid robot error (the header), s_i the scales.
struct ScanInformation {
  size_t points = 0;
  double sum_sq = 0.0;   // sum r_i^2 (mm^2)
  double sum_r = 0.0;    // sum r_i (mm)
  double sum_s2 = 0.0;   // sum s_i^2
  double sum_s4 = 0.0;   // sum s_i^4
  double g2 = 0.0;       // sum |g_i|^2 (the jitter's trace over the scan)
  double jitter4 = 0.0;  // sum over its profiles of |G_j^T G_j|_F^2 (the jitter's variance)
  Eigen::MatrixXd H;     // J^T J over the scan (kNumParams^2)
  Eigen::MatrixXd Hs;    // sum s_i^2 J_i^T J_i (kNumParams^2)
  Eigen::MatrixXd Jit;   // sum over its profiles (J^T G_j)(J^T G_j)^T (kNumParams^2)
  Eigen::MatrixXd C;     // J^T J_eta (kNumParams x 6)
  Eigen::MatrixXd E;     // J_eta^T J_eta (6 x 6)
  Eigen::MatrixXd Es;    // sum s_i^2 eta_i eta_i^T (6 x 6)
  Eigen::VectorXd Jr;    // J^T r (kNumParams)
  // robot_model "arm" (the header; empty otherwise): sum_j C_j A_j over the arm's cell errors
  // (kNumParams x kArmCellErrors, A's columns per unit of their std), the joint noise's
  // sum_j (C_j A_qj)(C_j A_qj)^T (kNumParams^2) and sum_j tr(E_j A_j A_j^T).
  Eigen::MatrixXd arm_D;
  Eigen::MatrixXd arm_noise;
  double arm_trace = 0.0;
};

// The accumulated second moments, over all kNumParams columns (parameter units).
struct InformationSums {
  Eigen::MatrixXd H;  // J^T J                    (kNumParams^2)
  // R^T R = J^T J, R upper triangular (kNumParams^2), from a QR of J itself; empty (sums
  // built by hand): taken from H's eigen-decomposition, with H's rounding floor.
  Eigen::MatrixXd R;
  Eigen::MatrixXd B;       // the sandwich's middle    (kNumParams^2)
  Eigen::MatrixXd Hs;      // sum s_i^2 J_i^T J_i      (kNumParams^2; empty: H)
  double sum_s2 = 0;       // sum s_i^2 (mm^2/px^2; 0: homoscedastic, N)
  double trace_robot = 0;  // tr(U J_eta^T J_eta)
  double sum_sq = 0;       // sum r_i^2 (mm^2)
  Eigen::VectorXd Jr;      // J^T r (kNumParams; the gradient of sum_sq / 2)
  // sum over the points Huber pulls c sign(r) J^T (kNumParams; empty: none): with Jr the
  // gradient of the fit's cost, sum psi(r_i) J_i (RemainingStep)
  Eigen::VectorXd Jpsi;
  size_t points = 0;  // N
  Eigen::MatrixXd O;  // c^2 sum over the points Huber pulls J^T J (kNumParams^2; empty: none)
  size_t pulled = 0;  // their number
  // J^T dr/dg over the accepted points (kNumParams x kNumPlateTolerances; the header), the
  // columns of the tolerances not stated zero; empty: none stated.
  Eigen::MatrixXd Hg;
  // Non-empty: the arm model could not be applied (its message); no covariance then.
  std::string arm_unreachable;
  DetectionNoise noise;  // sigma_v measured apart (solver/detection_noise.h); 0 triplets: not
  std::vector<ScanInformation>
      scans;  // per scan of the observations, in order (sums by hand: none)
};

struct CovarianceEstimate {
  bool computed = false;
  std::vector<int> params;      // the free parameters: rows and columns of the matrices
  Eigen::MatrixXd independent;  // C_ind, parameter units (mm, deg, px, 1)
  Eigen::MatrixXd robot;        // C_rob
  CovarianceType estimate = CovarianceType::kRobot;  // which one `std` is
  size_t points = 0;
  size_t points_pulled = 0;  // beyond Huber's c: pulling with the constant c (the header)
  int rank = 0;
  double s2_mm2 = 0.0;              // residual variance s^2
  double sigma2_mm2 = 0.0;          // its detection part (robot model), mean over points
  double sigma_v_px = 0.0;          // the detection noise in v (robot model)
  size_t sigma_v_triplets = 0;      // > 0: sigma_v measured from that many second differences
  Eigen::VectorXd singular_values;  // of J_x (weighted), descending
  Eigen::VectorXd normalized_singular_values;  // of J_n (unit columns), descending
  Eigen::MatrixXd singular_vectors;            // columns: J_n's right singular vectors
  // Per free parameter: it carries a null direction, so the data do not determine it and
  // Std() is NaN (the matrices keep the pseudo-inverse's minimum-norm values).
  std::vector<bool> undetermined;
  // The stated uncertainties' part (the header): C_stated (p x p, included in both matrices
  // above), S (p x (kNumParams + kNumPlateTolerances), zero in the columns without a stated u)
  // and those u (the fixed parameters', then the plate's). Empty: none stated.
  Eigen::MatrixXd stated;
  Eigen::MatrixXd stated_sensitivity;
  Eigen::VectorXd stated_u;
  // J^T J over every parameter, free or not (kNumParams^2): what a fit holding some of them
  // needs to carry their uncertainty over (solver/locate.h).
  Eigen::MatrixXd information;
  std::vector<std::string> warnings;

  const Eigen::MatrixXd& Chosen() const {
    return estimate == CovarianceType::kRobot ? robot : independent;
  }
  // The std of parameter i (NaN if i is not free, not computed or undetermined).
  double Std(int param) const;
  // The root of m(a, a) for the a-th free parameter of m = independent, robot or Chosen()
  // (NaN if undetermined).
  double StdAt(const Eigen::MatrixXd& m, size_t a) const;
  Eigen::MatrixXd Correlation() const;
};

// What LM's final stage in the detection form leaves behind: the roots v^_i of its last
// evaluation per point of the observations (NaN: none), at the parameters of its last
// evaluation — the solution, or a rejected last step a tiny step from it. They are the
// starts of the covariance's Newton at the solution: one step instead of the two or three
// from the detections (model/column_root.h); the roots found, and so the scales at the
// solution, are the same to Newton's tolerance. In float: a start needs no more (3e-5 px at
// v ~ 500 px, below the 1e-4 px tolerance: still one step), 17 MB at full density instead of
// 34. Empty: not available (the height form, Powell, plan, verify).
// `scales`: the s_i the final stage held fixed (taken at its start, solver/profile_cost.h),
// per point (NaN: none, the point in the height form). The covariance's residuals are then
// the stage's own, r_i = s_i (v_i - v^_i) with dr/dv = s_i, so that its sums describe the
// estimate the stage solved for (and the fit's gradient there, RemainingStep, is the stage's:
// with the slopes taken again at the solution the two estimating equations differ, measured
// 2.5 noise-only std apart on the paper preset at full density, 0.01 of its reported std).
// Empty: the slopes at the solution (DetectionScales).
struct FinalStageRows {
  std::vector<float> roots;
  // In float too: 6e-8 of each weight, which moves the fit's gradient here by ~1e-4 of a
  // noise-only std (RemainingStep) and the covariance by ~1e-7; 17 MB at full density
  // instead of 34 (170 MB at ten times).
  std::vector<float> scales;
  bool empty() const { return roots.empty(); }
};

// H, B, ... over the final stage's points (see the header comment), with the final stage's
// residual form (the detection form's scales taken at `values`; `rows`, when given, the
// starts of the Newton there) and loss: Gated(g), Huber(c) or Squared (every point counts;
// Cauchy is not a final stage's loss). `wanted`, when given: the intrinsics whose columns
// are needed (a calibration's free ones and those with a stated u); the others' rows and
// columns of H, B, R, ... are left zero, and each point's row is 6 numbers shorter with six
// intrinsics held (the factor's 2 n K^2 flops: K = 13 instead of 19; docs/benchmarks.md,
// "Page faults, and fewer passes over the points"). The poses' columns are always
// summed (the robot's terms need the plate's). nullptr: every column the observations' kind
// fills (plan and verify look at parameters a calibration held).
InformationSums AccumulateInformation(const Observations& obs, const ParamVector& values,
                                      const PlateGeometry& plate, const PlateSurface& surface,
                                      const PointLoss& loss, ResidualForm form,
                                      const UncertaintyOptions& options, int threads,
                                      const FinalStageRows* rows = nullptr,
                                      const ParamFlags* wanted = nullptr);

// R alone (R^T R = J^T J over every kNumParams column, J the residuals' Jacobian with plain
// squares, every point with a finite residual), over every `profile_stride`-th profile: what
// the gauge search (solver/gauge.h) needs, without the robot's and the noise's sums.
Eigen::MatrixXd SquareRootInformation(const Observations& obs, const ParamVector& values,
                                      const PlateGeometry& plate, const PlateSurface& surface,
                                      ResidualForm form, int profile_stride, int threads);

// The Newton step left at `estimate`'s values (solver/closing_step.h): delta = -H^+ g over
// the free parameters, g = Jr + Jpsi the fit's gradient, H^+ = C_ind / s^2; *lambda its length
// in C_ind's metric (noise-only std), *max_share the largest |delta_k| / std_k over the
// reported std. False (both NaN) if the estimate was not computed or a std is undetermined.
bool RemainingStep(const InformationSums& sums, const CovarianceEstimate& estimate, double* lambda,
                   double* max_share);

// The linear algebra of the header on given sums (tested on closed-form linear models);
// `stated_u`: the fixed parameters' stated uncertainties (0: exact); the plate's from
// options (with sums.Hg).
CovarianceEstimate CovarianceFromInformation(const InformationSums& sums, const ParamFlags& free,
                                             const ParamVector& weights,
                                             const UncertaintyOptions& options,
                                             const ParamVector& stated_u = ParamVector{});

}  // namespace lpcal

#endif  // LPCAL_SOLVER_COVARIANCE_H_
