#include "solver/closing_step.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace lpcal {

NewtonDecrement DecrementFromSlots(const GramSlots& slots, const ParamVector& values) {
  NewtonDecrement d;
  const int m = static_cast<int>(slots.columns.size());
  if (m == 0 || slots.blocks.empty()) return d;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m + 1, m + 1);
  long points = 0;
  for (const BlockGram& b : slots.blocks) {  // in block order: the same sums on any thread count
    if (!b.set || static_cast<int>(b.gram.size()) != (m + 1) * (m + 1)) return d;
    for (int k = 0; k < kNumParams; ++k) {
      if (b.at[k] != values[k]) return d;
    }
    G += Eigen::Map<const Eigen::MatrixXd>(b.gram.data(), m + 1, m + 1);
    points += b.points;
  }
  if (points <= m) return d;
  const Eigen::MatrixXd H = G.topLeftCorner(m, m);
  const Eigen::VectorXd g = G.col(m).head(m);
  const Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success) return d;
  d.step = -llt.solve(g);
  d.s2 = G(m, m) / static_cast<double>(points - m);
  if (!(d.s2 > 0.0) || !d.step.allFinite()) return d;
  // delta^T H delta = -g^T delta (delta solves H delta = -g).
  d.lambda = std::sqrt(std::max(0.0, -g.dot(d.step)) / d.s2);
  d.valid = std::isfinite(d.lambda);
  return d;
}

bool TakeClosingStep(double lambda, double previous_lambda, double tol, double* predicted) {
  *predicted = std::numeric_limits<double>::infinity();
  if (!(tol > 0.0) || !std::isfinite(lambda)) return false;
  if (previous_lambda > 0.0) *predicted = std::min(1.0, lambda / previous_lambda) * lambda;
  // Within tol already: the closing step leaves less than it had (Gauss-Newton contracts).
  if (lambda <= tol) *predicted = std::min(*predicted, lambda);
  return *predicted <= 0.5 * tol || lambda <= tol;
}

}  // namespace lpcal
