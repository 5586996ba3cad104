// Is a finished calibration still right? (`lpcal verify`, docs/plan-and-verify.md)
//
// New scans of the plate are located with the calibration (solver/locate.h: intrinsics and
// hand-eye held, the plate's pose q fitted) and two statistics are judged against the
// distribution they have if the calibration still holds (H0), each at a stated false-alarm
// rate.
//
// 1. Consistency (always). T = sum_i r_i^2 over the located fit's points within kGateRms
//    times its DEV (detection form, the final stage's surface: solver/covariance.h). Under H0 the
//    residuals are x = e + J_eta eta + j + J_c dc: detection noise (var sigma_v^2 s_i^2), each
//    scan's rigid robot error eta_k ~ N(0, U) and the jitter j (the calibration's stated accuracy,
//    solver/covariance.h), and the calibration's own error dc ~ N(0, C_c) in the held
//    parameters c; the plate fit removes their projection, r = A x, A = I - J_q H_qq^-1 J_q^T.
//    With G = [J_eta,1 .. J_eta,K, J_c] and z = (eta_1 .. eta_K, dc) ~ N(0, W^2),
//    W^2 = diag(U, .., U, C_c):
//      T = e'Ae + j'Aj + 2 e'AGz + z' W N W z,   N = G^T A G  ((6K + m)^2),
//    so T is a Gaussian part plus sum_i lambda_i chi^2_1, lambda_i the eigenvalues of W N W
//    (a generalized chi-square). The Gaussian part: mean
//      sigma_v^2 (sum s_i^2 - tr(H_qq^-1 H_s,qq)) + u_j^2 (sum |g_i|^2 - tr(H_qq^-1 Jit_qq)),
//    variance 2 sigma_v^4 sum s_i^4 + 2 u_j^4 sum_profiles |G_j^T G_j|^2 + 4 sigma_v^2
//    tr(W M_s W) + (kNoiseModelTolerance x the noise's mean)^2 (M_s = diag over the scans of sum
//    s_i^2 eta_i eta_i^T and H_s,cc; the projections' corrections to the variance, O(6/N) relative,
//    and the jitter-robot cross term are left out: estimated from the paper preset's sizes, not
//    measured, each below 1e-3 of the robot's 2 sum lambda_i^2; verify_test's Monte Carlo of the
//    linear model, projections included and jitter absent, matches the variance to 0.3 %). E[T]
//    equals the closed form tr(A Sigma) = sigma_v^2 (sum s^2
//    - tr(H^-1 H_s,qq))
//    + tr(U J_eta^T J_eta) - tr(H^-1 B_qq) + tr(C_c (H_cc - H_cq H^-1 H_qc)) (verify_test).
//    The threshold is the (1 - alpha_T) quantile of seeded draws of that distribution; the
//    p-value the share of draws at or above T. sigma_v is the new scans' own (second
//    differences of the flat tops, solver/detection_noise.h: blind to the robot), else the
//    calibration's; U the calibration's stated accuracy (uncertainty.u_robot_mm ...).
//    Per scan, T_k = sum over its points, N_k = G^T A^T P_k A G (P_k its rows): each scan's
//    own distribution the same way, judged at alpha_T / K (which scans disagree).
// 2. The calibration's parameters (always). How far the new scans pull the held parameters
//    c (intrinsics, hand-eye): with the plate profiled out (L = [-H_cq H_qq^-1, I] over the
//    columns (q, c)) the gradient g = L J^T r, and one Gauss-Newton step of c alone,
//      dc = -S^-1 g,   S = L H L^T = H_cc - H_cq H_qq^-1 H_qc,
//    whose covariance under H0 (the same x as above) is
//      Cov(dc) = S^-1 L (sigma_v^2 H_s + B + H_.c C_c H_c.) L^T S^-1,
//    and d^2 = dc' Cov(dc)^+ dc ~ chi^2 with rank(Cov) degrees of freedom (the pseudo-inverse
//    on unit-diagonal scaling, eigenvalues below kNullEigenvalue of the largest left out: an
//    exact null lies at ~1e-16, a determined direction above ~1e-6). This is the test that
//    sees a moved hand-eye: T above is dominated by the robot's 6 K per-scan errors, while a
//    hand-eye change acts in 6 directions. Per block (the hand-eye, the intrinsics) the same
//    on the block's marginal: which part moved.
// 3. Plate position (only when the plate is stated unmoved since the calibration). The
//    located pose against the calibration's: dq = q_loc - q_cal, with
//      Cov(dq) = C_fit + K C_cc K^T + C_qq - K C_cq - C_qc K^T,   K = -H_qq^-1 H_qc
//    (C_fit the located fit's robot estimate; C the calibration's covariance, whose errors
//    in c and q are correlated), d^2 = dq' Cov^-1 dq ~ chi^2_6 under H0.
// The tests share alpha (Bonferroni: alpha / n each), so the false-alarm rate is at most
// alpha.
//
// What moved: the block of test 2 with the smaller p-value (the hand-eye or the intrinsics),
// with its one-step change; test 3 alone failing: the plate (or the robot's base, or a
// hand-eye change these poses cannot tell from a plate move); test 1 alone: the residuals
// exceed what the stated robot accuracy allows (the robot, or the data).
//
// The false-alarm rate holds when the stated robot accuracy is right (scripts/verify-check.sh
// measures it over seeds); a stated accuracy too small raises it, and the ratio T / E[T]
// printed says by how much the data exceed the statement.
#ifndef LPCAL_SOLVER_VERIFY_H_
#define LPCAL_SOLVER_VERIFY_H_

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "model/scan_set.h"
#include "solver/calibration_options.h"
#include "solver/covariance.h"
#include "solver/locate.h"
#include "solver/types.h"

namespace lpcal {

// Test 1 counts the points within this many times the located fit's DEV (the paper's gated
// RMS deviation): under H0 a point beyond is a gross outlier (the robot's per-scan error and
// the noise together reach 8 RMS with a chance below 1e-9 for Gaussian errors). The DEV is
// the fit's RMS deviation, close to sqrt(T / N), which over the H0 runs of
// docs/plan-and-verify.md lay within 0.77-1.32 x the RMS predicted (T / E[T] 0.59-1.75).
constexpr double kGateRms = 8.0;
// Test 1's Gaussian part: the detection noise's share of E[T] is known to this relative
// standard uncertainty, one error common to every scan (sigma_v is measured on the flat tops
// by second differences and carried to every point through the scales s_i, to first order;
// the final surface is the plate blended over 5 um). Measured on detection-only scans of the
// calibrated cell (40 runs, scripts/verify-check.py): T / E[T] = 0.96-1.03, so 5 % puts the
// threshold of the 0.5 % test (2.6 x 5 %: 1.13) four times the largest excess (3 %) above 1.
constexpr double kNoiseModelTolerance = 0.05;
// Test 2's pseudo-inverse: eigenvalues of the unit-diagonal covariance below this share of
// the largest are null directions (see the header).
constexpr double kNullEigenvalue = 1e-10;

struct VerifyOptions {
  double false_alarm = 0.01;   // alpha: the chance of failing a calibration that still holds
  bool plate_unmoved = false;  // the plate has not moved since the calibration: test 2 too
  int draws = 100000;          // draws of the global distribution (per scan: draws / 5)
  uint64_t seed = 1;
  std::string Check() const;  // empty when valid, else the problems
};

// T = gaussian part + sum_i lambda_i chi^2_1 (the header).
struct ResidualDistribution {
  double gaussian_mean = 0.0;
  double gaussian_var = 0.0;
  Eigen::VectorXd lambda;
  double Mean() const { return gaussian_mean + lambda.sum(); }
  double Variance() const { return gaussian_var + 2.0 * lambda.squaredNorm(); }
};

// Sorted seeded draws of d (lambda_i below 1e-12 of the largest skipped).
std::vector<double> DrawSorted(const ResidualDistribution& d, int draws, uint64_t seed);
// The share of sorted draws at or above x, and the p-quantile of the draws.
double UpperTail(const std::vector<double>& sorted, double x);
double Quantile(const std::vector<double>& sorted, double p);
// P(chi^2_k >= x): the regularized upper incomplete gamma Q(k/2, x/2) (series below
// a + 1, Lentz's continued fraction above), and the p-quantile (bisection).
double ChiSquareUpperTail(double x, int k);
double ChiSquareQuantile(double p, int k);

struct ScanCheck {
  std::string id;
  size_t points = 0;
  double statistic_mm2 = 0.0;  // T_k
  double expected_mm2 = 0.0;   // E[T_k]
  double threshold_mm2 = 0.0;  // its (1 - alpha_T / K) quantile
  double mean_mm = 0.0;        // the scan's mean residual
  bool disagrees = false;
};

// Test 2 on a set of parameters.
struct ParameterTest {
  std::vector<int> params;
  int dof = 0;
  double d2 = 0.0, threshold = 0.0, p_value = 1.0;
  bool passed = true;
};

struct VerifyResult {
  bool computed = false;  // false: no decision (the reason in warnings)
  bool holds = false;     // the decision
  LocateResult located;
  double sigma_v_px = 0.0;
  bool sigma_v_measured = false;  // from the new scans (else the calibration's)
  double false_alarm = 0.0;
  // Test 1.
  double alpha_consistency = 0.0;
  size_t points = 0;
  double gate_mm = 0.0;  // the points within it count (kGateRms)
  double statistic_mm2 = 0.0, expected_mm2 = 0.0, threshold_mm2 = 0.0, p_value = 1.0;
  double robot_share = 0.0;  // of E[T]: the robot's and the calibration's (sum lambda)
  bool consistent = true;
  std::vector<ScanCheck> scans;
  // Test 2: dc per parameter (NaN where not held) and its std; all, the hand-eye's, the
  // intrinsics'.
  ParamVector parameter_shift{}, parameter_shift_std{};
  ParameterTest parameters, hand_eye, intrinsics;
  // Test 3.
  bool plate_tested = false;
  std::array<double, 6> plate_shift{};      // q_loc - q_cal (mm, deg)
  std::array<double, 6> plate_shift_std{};  // the roots of Cov(dq)'s diagonal
  double plate_d2 = 0.0, plate_threshold = 0.0, plate_p_value = 1.0;
  bool plate_in_place = true;
  double alpha_each = 0.0;  // every test's share of the false-alarm rate
  // What moved.
  LikelyCause cause = LikelyCause::kNone;
  std::vector<std::string> reasons;  // the decision in words, most important first
  std::vector<std::string> warnings;
};

// options.values: the calibration's parameters (the plate's as the calibration found it);
// `calibration`: its covariance over every parameter it estimated (plate included), empty
// if the file holds none; `calibration_sigma_v_px` its detection noise (used when the new
// scans have too few flat-top second differences).
VerifyResult VerifyCalibration(const ScanSet& scans, const CalibrationOptions& options,
                               const ParameterCovariance& calibration,
                               double calibration_sigma_v_px, const VerifyOptions& verify,
                               const std::atomic<bool>* cancel = nullptr);

// Test 1's distributions from the located fit's sums (exposed for verify_test): the global
// one and each scan's. `free_held`: the calibration's parameters c (held by the locate) with
// covariance C_c (m x m, parameter units).
struct ConsistencyModel {
  ResidualDistribution total;
  std::vector<ResidualDistribution> per_scan;
};
ConsistencyModel BuildConsistencyModel(const InformationSums& sums, const std::vector<int>& held,
                                       const Eigen::MatrixXd& held_covariance, double sigma_v_px,
                                       const UncertaintyOptions& robot);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_VERIFY_H_
