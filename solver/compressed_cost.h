// A residual block of many residuals handed to Ceres in compressed form: the same
// Levenberg–Marquardt steps, cost and model cost, from m + 1 rows instead of n.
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
// F: the triangular factor of A by Householder QR (A = Q F), after scaling A's columns to unit
// norm (F = R S with S the norms: QR's rounding is then relative to each column, not to the
// largest). A factor of G itself (a pivoted LDL^T of A^T A) was tried first: it reproduces G
// to rounding, yet on the full-density detection-only simulation LM then needed 44
// iterations instead of 16 and ended on the parameter tolerance, not the function
// tolerance — near the optimum J^T r is ~1e-4 of |J| |r| and a factor of the Gram matrix
// resolves it no better than eps |G|; QR of A keeps it to eps |J| |r| and gave the same 16
// iterations, the same DEV to 1e-15 mm (docs/benchmarks.md). It is also the faster here:
// Eigen's QR of a 650 x 28 block took about a quarter of the time of its product A^T A
// (107 against 398 us, SSE2 build, a microbenchmark on this machine).
// An exactly null direction of J stays at QR's floor in F too, but the covariance keeps its
// own QR of every point's row (solver/covariance.h).
//
// An evaluation without Jacobians (a candidate step's cost) computes the n residuals and
// returns r~ = (|r|, 0, ..., 0): the same cost, no factorization. Ceres' per-residual output
// (Problem::Evaluate's residual vector) is therefore not the points' residuals: callers that
// need those evaluate the inner cost (solver/deviation.h, solver/covariance.h do).
#ifndef LPCAL_SOLVER_COMPRESSED_COST_H_
#define LPCAL_SOLVER_COMPRESSED_COST_H_

#include <ceres/cost_function.h>

#include <memory>
#include <vector>

namespace lpcal {

class CompressedCost : public ceres::CostFunction {
 public:
  // Takes ownership of `inner`. held[b]: the columns of parameter block b whose Jacobian is
  // not used (a SubsetManifold's fixed indices; every column of a constant block).
  CompressedCost(ceres::CostFunction* inner, const std::vector<std::vector<int>>& held);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // m: the columns compressed (the num_residuals() - 1).
  int active_columns() const { return m_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  // Per block, its active columns (indices into the block).
  std::vector<std::vector<int>> active_;
  int m_ = 0;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_COMPRESSED_COST_H_
