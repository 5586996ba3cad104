#include "solver/closing_step.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace lpcal {

Eigen::MatrixXd UnpackGram(const std::vector<double>& packed, int k) {
  Eigen::MatrixXd G(k, k);
  for (int i = 0; i < k; ++i) {
    for (int j = i; j < k; ++j) G(i, j) = G(j, i) = packed[PackedIndex(i, j, k)];
  }
  return G;
}

NewtonDecrement DecrementFromSlots(const GramSlots& slots, const ParamVector& values) {
  NewtonDecrement d;
  const int m = static_cast<int>(slots.columns.size());
  if (m == 0 || slots.blocks.empty()) return d;
  std::vector<double> sum(PackedSize(m + 1), 0.0);
  long points = 0;
  for (const BlockGram& b : slots.blocks) {  // in block order: the same sums on any thread count
    if (!b.set || b.gram.size() != sum.size()) return d;
    for (int k = 0; k < kNumParams; ++k) {
      if (b.at[k] != values[k]) return d;
    }
    for (size_t e = 0; e < sum.size(); ++e) sum[e] += b.gram[e];
    points += b.points;
  }
  const Eigen::MatrixXd G = UnpackGram(sum, m + 1);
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
