// The final stage's stop in units of the parameters' own standard deviation, and the closing
// Gauss-Newton step.
//
// Ceres' function tolerance stops LM on a relative cost change: 1e-9 of the cost is, at 4 M
// points, a step of a few hundredths of a standard deviation, but what it means depends on
// the number of points and the noise. The statistical measure of how far an iterate x is
// from the least-squares optimum is the length of the Gauss-Newton step left there, in the
// metric of the estimate's own covariance (the relative offset criterion of Bates & Watts,
// Technometrics 1981, is this length over sqrt(p) held below a small threshold):
//   g = J~^T r~,  H = J~^T J~       (over the free columns, at x: the blocks Ceres factors)
//   delta = -H^-1 g                 (the Gauss-Newton step from x)
//   lambda = sqrt(delta^T H delta) / s = sqrt(g^T H^-1 g) / s,   s^2 = |r~|^2 / (N - m)
// i.e. |delta| in the metric of C_ind = s^2 H^-1, the noise-only covariance (solver/
// covariance.h). By Cauchy-Schwarz every linear combination a^T delta (every parameter) is
// then within lambda of its own noise-only std, and the reported std (the robot estimate) is
// never smaller than that.
//
// The compressed blocks (solver/compressed_cost.h) give g and H exactly, from m + 1 rows per
// profile: each block writes its Gram matrix [J~_m | r~]^T [J~_m | r~] into its slot at every
// Jacobian evaluation (with the parameters it was evaluated at), and the sums over the slots,
// in block order (the same on any thread count), are J^T J, J^T r and |r|^2 of the whole
// final stage at the point Ceres' last Jacobian was taken: after every iteration Ceres'
// callbacks run at the current point with its Jacobian (an accepted step's Jacobian is
// evaluated before them, a rejected one leaves both where they were).
//
// Gauss-Newton converges linearly on this problem (the residuals' curvature, largest under a
// robot's pose errors): lambda_k = rho lambda_(k-1), measured rho 0.004 (detection noise
// only) to 0.045-0.08 (the paper preset's robot), docs/benchmarks.md. After iteration k the step
// left, taken without a further cost evaluation, leaves about rho lambda_k, rho estimated as
// lambda_k / lambda_(k-1). The stage stops and takes that closing step when
//   lambda_k <= tol   or   (lambda_k / lambda_(k-1)) lambda_k <= tol / 2
// (tol: solver.final_step_tolerance_std; within tol the point is converged already and the
// step leaves less; the factor 2 a margin for the estimate of rho), which
// saves the last one or two iterations (a cost and a Jacobian evaluation each) that only
// confirm the optimum. The step is checked where it lands: the uncertainty's pass at the
// solution has g and H there (solver/covariance.h, with Huber's pulled points' constant pull
// in g), and the lambda left at the solution is in the result; measured beyond tol, the final
// stage is solved again to Ceres' function tolerance (solver/calibrate.cc). The check's own
// floor is ~1e-4 std (the scales it takes in float, covariance.h FinalStageRows): tol >= 1e-3.
#ifndef LPCAL_SOLVER_CLOSING_STEP_H_
#define LPCAL_SOLVER_CLOSING_STEP_H_

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "model/parameters.h"

namespace lpcal {

// One compressed block's share, written by its Jacobian evaluation.
struct BlockGram {
  bool set = false;
  int points = 0;              // the block's residuals (the profile's points)
  double at[kNumParams] = {};  // the parameters it was evaluated at (intrinsics, hand-eye, plate)
  // (m + 1) x (m + 1), symmetric: its upper triangle by rows (PackedIndex), half the memory
  // of the full matrix (63,900 blocks at ten times the full density: 97 MB, not 184)
  std::vector<double> gram;
};

// Entry (i, j), i <= j, of a packed k x k upper triangle.
inline size_t PackedIndex(int i, int j, int k) {
  return static_cast<size_t>(i) * k - static_cast<size_t>(i) * (i - 1) / 2 + (j - i);
}
inline size_t PackedSize(int k) { return static_cast<size_t>(k) * (k + 1) / 2; }
// The symmetric matrix of a packed triangle.
Eigen::MatrixXd UnpackGram(const std::vector<double>& packed, int k);

// The slots of one problem's blocks; `columns`: the m active columns in the blocks' order
// (indices into the kNumParams parameters).
struct GramSlots {
  std::vector<int> columns;
  std::vector<BlockGram> blocks;
};

struct NewtonDecrement {
  bool valid = false;    // every block's slot at `values`, H positive definite
  double lambda = 0.0;   // the step left, in noise-only std (the header)
  double s2 = 0.0;       // |r~|^2 / (N - m)
  Eigen::VectorXd step;  // delta over `columns`
};

// The Newton decrement at `values` from the slots (invalid if a slot is unset or was written
// at other parameters, or H is not positive definite).
NewtonDecrement DecrementFromSlots(const GramSlots& slots, const ParamVector& values);

// The stop rule of the header: whether to stop and take the closing step, given lambda_k,
// lambda_(k-1) (<= 0: none yet) and tol. *predicted receives the error expected after it.
bool TakeClosingStep(double lambda, double previous_lambda, double tol, double* predicted);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CLOSING_STEP_H_
