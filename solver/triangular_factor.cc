#include "solver/triangular_factor.h"

#include <glog/logging.h>

#include <cmath>

namespace lpcal {

void TriangularFactor::Reset(int columns) {
  CHECK_GE(columns, 0);
  columns_ = columns;
  pending_ = 0;
  r_.setZero(columns, columns);
  chunk_.resize(kChunkRows, columns);
}

void TriangularFactor::AddRows(const Eigen::MatrixXd& rows) {
  CHECK_EQ(rows.cols(), columns_);
  for (Eigen::Index i = 0; i < rows.rows(); ++i) AddRow(&rows(i, 0), nullptr, rows.outerStride());
}

void TriangularFactor::Fold() {
  const int b = pending_;
  if (b == 0) return;
  pending_ = 0;
  const int K = columns_;
  double* C = chunk_.data();
  using Column = Eigen::Map<Eigen::VectorXd>;
  for (int k = 0; k < K; ++k) {
    Column ck(C + k * kChunkRows, b);
    const double tail = ck.squaredNorm();
    if (tail == 0.0) continue;  // nothing below R_kk: no reflection
    const double rkk = r_(k, k);
    const double norm = std::sqrt(rkk * rkk + tail);
    const double beta = rkk >= 0.0 ? -norm : norm;
    const double v0 = rkk - beta;  // |v0| >= norm > 0: no cancellation
    const double tau = (beta - rkk) / beta;
    ck *= 1.0 / v0;  // v's tail
    r_(k, k) = beta;
    for (int j = k + 1; j < K; ++j) {
      Column cj(C + j * kChunkRows, b);
      const double tw = tau * (r_(k, j) + ck.dot(cj));
      r_(k, j) -= tw;
      cj -= tw * ck;
    }
  }
}

}  // namespace lpcal
