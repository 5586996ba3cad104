// A residual block of many residuals handed to Ceres in compressed form: the same
// Levenberg–Marquardt steps, cost and model cost, from m + 1 rows (or fewer) instead of n.
//
// The inner cost (one profile, solver/profile_cost.h) has n residuals r (n ~ 650) and a
// Jacobian J over its parameter blocks; only m of J's columns matter (the free ones: a
// column held by a SubsetManifold is dropped by its PlusJacobian, so its values never reach
// the linear algebra). With A = [J_m | r] (n x (m + 1)) and its Gram matrix
//   G = A^T A = [J_m^T J_m   J_m^T r ]
//               [r^T J_m     r^T r   ]
// any F ((m + 1) x (m + 1)) with F^T F = G gives a block of m + 1 residuals
//   r~ = F e_{m+1} (F's last column),   J~ = F's first m columns (scattered back into the
//   blocks' layout, zero in the held columns)
// for which J~^T J~ = J_m^T J_m, J~^T r~ = J_m^T r and |r~|^2 = |r|^2: the normal equations
// (J^T J + lambda D) dx = -J^T r, the cost |r|^2 / 2, the model cost of a step and the
// gradient — everything Ceres' LM computes from a block — are those of the full block,
// while Ceres stores and multiplies m + 1 rows per profile instead of n (4.2 M x 18 doubles,
// 606 MB, at full density; 6,390 x 19 here). D = diag(J^T J) (Jacobi scaling and LM's
// damping) is the same too.
//
// F: the triangular factor of A by Householder QR (A = Q F; solver/triangular_factor.h, the
// rows added one at a time), after scaling A's columns to unit norm (F = R S with S the
// norms: QR's rounding is then relative to each column, not to the largest). A factor of the
// Gram matrix itself (a pivoted LDL^T of A^T A) was tried first: it reproduces A^T A to
// rounding, yet on the full-density detection-only simulation LM then needed 44 iterations
// instead of 16 and ended on the parameter tolerance, not the function tolerance — near the
// optimum J^T r is ~1e-4 of |J| |r| and a factor of the Gram matrix resolves it no better
// than eps |A^T A|; QR of A keeps it to eps |J| |r| and gave the same 16 iterations, the same
// DEV to 1e-15 mm (docs/benchmarks.md). It is also the faster here: Eigen's QR of a 650 x 28
// block took about a quarter of the time of its product A^T A (107 against 398 us, SSE2
// build, a microbenchmark on this machine). An exactly null direction of J stays at QR's
// floor in F too, but the covariance keeps its own factor of every point's row
// (solver/covariance.h).
//
// Twist form (the inner cost a ProfileCost with more than six free pose columns). A
// profile's pose columns are J_pose = G T (solver/profile_cost.h: G the n x 6 twist rows, T
// the profile's 6 x 12 map; not the Gram matrix above), so with
//   A' = [J_intr,m | G | r] = Q F'   (m_intr + 6 + 1 columns),
//   A  = [J_intr,m | J_pose,m | r] = A' diag(I, T_m, 1) = Q F' diag(I, T_m, 1),
// F = F' diag(I, T_m, 1) ((m_intr + 7) x (m + 1), no longer triangular) has F^T F = A^T A as
// before: Ceres sees m_intr + 7 rows per profile (13 with 6 free intrinsics and 12 free pose
// numbers, in place of 19), and the QR's 2 n K^2 flops fall by (13/19)^2 (docs/benchmarks.md,
// "Fewer columns": the compressed Jacobian 0.61 -> 0.52 s at full density).
//
// An evaluation without Jacobians (a candidate step's cost) computes the n residuals and
// returns r~ = (|r|, 0, ..., 0): the same cost, no factorization. Ceres' per-residual output
// (Problem::Evaluate's residual vector) is therefore not the points' residuals: callers that
// need those evaluate the inner cost (solver/deviation.h, solver/covariance.h do).
//
// With a slot (set_slot), every evaluation with Jacobians also writes the Gram matrix of the
// block Ceres receives, [J~_m | r~]^T [J~_m | r~] over the active columns in block order, and
// the parameters it was taken at: the final stage's stop in std (solver/closing_step.h).
#ifndef LPCAL_SOLVER_COMPRESSED_COST_H_
#define LPCAL_SOLVER_COMPRESSED_COST_H_

#include <ceres/cost_function.h>

#include <memory>
#include <vector>

#include "solver/closing_step.h"
#include "solver/profile_cost.h"

namespace lpcal {

class CompressedCost : public ceres::CostFunction {
 public:
  // Takes ownership of `inner`. held[b]: the columns of parameter block b whose Jacobian is
  // not used (a SubsetManifold's fixed indices; every column of a constant block).
  CompressedCost(ceres::CostFunction* inner, const std::vector<std::vector<int>>& held);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // m: the active columns.
  int active_columns() const { return m_; }
  // The columns factored (num_residuals() - 1): m, or m_intr + 6 in the twist form.
  int factored_columns() const { return factored_; }
  // The active columns as kNumParams indices, in the blocks' order (intrinsics, hand-eye,
  // plate: the CalibrationProblem's layout).
  std::vector<int> ActiveParams() const;
  // Where each Jacobian evaluation leaves its Gram matrix (nullptr: nowhere); not owned.
  void set_slot(BlockGram* slot) { slot_ = slot; }

 private:
  void WriteSlot(double const* const* parameters, const double* residuals,
                 double** jacobians) const;

  std::unique_ptr<ceres::CostFunction> inner_;
  const ProfileCost* profile_ = nullptr;  // inner_ as a ProfileCost (else nullptr)
  bool twist_ = false;                    // the twist form (the header)
  int factored_ = 0;
  // Per block, its active columns (indices into the block).
  std::vector<std::vector<int>> active_;
  int m_ = 0;
  BlockGram* slot_ = nullptr;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_COMPRESSED_COST_H_
