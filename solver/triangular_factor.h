// The triangular factor of a tall matrix, its rows taken a chunk at a time.
//
// A (n x K, n >> K; a profile's 650 rows of [J | r], solver/compressed_cost.h, or of
// [J_q | L | r], solver/covariance.h) has the QR factorization A = Q R, R (K x K) upper
// triangular with
//   R^T R = A^T A.
// Its rows arrive one at a time (AddRow) into a chunk C of at most kChunkRows rows; a full
// chunk is folded into R by Householder reflections of the stacked [R; C] (LAPACK's
// triangular-pentagonal QR, dtpqrt): for column k,
//   x = [R_kk; C_(:,k)]    (R's rows below k are zero in column k: R stays triangular)
//   beta = -sign(R_kk) |x|,   v = [1; C_(:,k) / (R_kk - beta)],   tau = (beta - R_kk) / beta
//   R_kk <- beta;   for j > k:  w = R_kj + v^T C_(:,j),  R_kj -= tau w,  C_(:,j) -= tau w v
// (a column of C already zero leaves column k as it is). The reflections are those of a
// Householder QR of [R; C], so R is backward stable as A's own QR is (each column's rounding
// relative to that column); it differs from Eigen's HouseholderQR of A only by rounding and
// the signs of its rows, which R^T R does not see.
//
// Why rows one at a time: the callers build A's rows from the inner Jacobian as they go, so
// no n x K block is allocated, copied and touched (Eigen's HouseholderQR copies its input).
// The flops are Householder's, 2 n K^2; the time is Eigen's or a little less (Google
// Benchmark, test/residual_benchmark.cc, 650 rows, median of 3: 13 columns 23.3 us against
// Eigen's 27.2, 19 columns 46.3 against 51.2, 28 columns 92.8 against 99.6). Both run near
// the SSE2 build's peak; the gain of issue 14 is in having fewer columns (the twist form,
// solver/compressed_cost.h), not in this loop.
#ifndef LPCAL_SOLVER_TRIANGULAR_FACTOR_H_
#define LPCAL_SOLVER_TRIANGULAR_FACTOR_H_

#include <Eigen/Core>

namespace lpcal {

class TriangularFactor {
 public:
  static constexpr int kChunkRows = 64;

  explicit TriangularFactor(int columns = 0) { Reset(columns); }
  // R = 0 (K = columns), no rows pending.
  void Reset(int columns);

  // Row i of A (K values at row[j * stride]), stored as given; `scale` (if given, K values)
  // multiplies it column by column on the way in.
  void AddRow(const double* row, const double* scale = nullptr, Eigen::Index stride = 1) {
    double* c = chunk_.data() + pending_;
    if (scale == nullptr) {
      for (int j = 0; j < columns_; ++j) c[j * kChunkRows] = row[j * stride];
    } else {
      for (int j = 0; j < columns_; ++j) c[j * kChunkRows] = row[j * stride] * scale[j];
    }
    if (++pending_ == kChunkRows) Fold();
  }
  // The K rows of another factor (or any rows): R^T R gains rows^T rows.
  void AddRows(const Eigen::MatrixXd& rows);

  // R (K x K, upper triangular, zero below) over every row added so far.
  const Eigen::MatrixXd& R() {
    Fold();
    return r_;
  }
  int columns() const { return columns_; }

 private:
  // Folds the pending rows of the chunk into R (above) and empties it.
  void Fold();

  int columns_ = 0;
  int pending_ = 0;
  Eigen::MatrixXd r_;
  // kChunkRows x K, column-major: column j of C at chunk_.data() + j * kChunkRows.
  Eigen::Matrix<double, kChunkRows, Eigen::Dynamic> chunk_;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_TRIANGULAR_FACTOR_H_
