#include "solver/triangular_factor.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <random>

namespace lpcal {
namespace {

// n x K with unequal column scales (1, 10, 100, ...: as a Jacobian's columns in mm, deg, px).
Eigen::MatrixXd Block(int n, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd a(n, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < n; ++i) a(i, j) = g(rng) * std::pow(10.0, j % 4);
  }
  return a;
}

Eigen::MatrixXd FactorOf(const Eigen::MatrixXd& a) {
  TriangularFactor f(static_cast<int>(a.cols()));
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = a;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) f.AddRow(rows.row(i).data());
  return f.R();
}

// R^T R against A^T A summed directly in long double (an independent computation), entry by
// entry relative to sqrt(G_ii G_jj): Householder QR is backward stable column by column, so
// the error stays within a few ulp (measured: 9e-16 at most, over 13, 19 and 28 columns);
// 1e-13 leaves two orders of room and is ten below a missing row (which changes an entry by
// ~1/650 of itself).
void ExpectGram(const Eigen::MatrixXd& a, const Eigen::MatrixXd& r) {
  const int k = static_cast<int>(a.cols());
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      long double g = 0.0L, gi = 0.0L, gj = 0.0L;
      for (Eigen::Index t = 0; t < a.rows(); ++t) {
        g += static_cast<long double>(a(t, i)) * a(t, j);
        gi += static_cast<long double>(a(t, i)) * a(t, i);
        gj += static_cast<long double>(a(t, j)) * a(t, j);
      }
      const double rtr = r.col(i).dot(r.col(j));
      const double scale = std::sqrt(static_cast<double>(gi * gj));
      EXPECT_LE(std::abs(rtr - static_cast<double>(g)), 1e-13 * scale) << i << ", " << j;
    }
  }
}

TEST(TriangularFactor, ReproducesTheGramMatrixAndEigensFactor) {
  for (int cols : {13, 19, 28}) {
    const Eigen::MatrixXd a = Block(650, cols, 3 + cols);  // 650: 10 full chunks and 10 rows
    const Eigen::MatrixXd r = FactorOf(a);
    ASSERT_EQ(r.rows(), cols);
    for (int i = 0; i < cols; ++i) {
      for (int j = 0; j < i; ++j) EXPECT_EQ(r(i, j), 0.0);
    }
    ExpectGram(a, r);
    // Eigen's HouseholderQR of the whole block: the same R up to the signs of its rows
    // (R is unique up to them for a full-rank A), to the same backward error (measured:
    // 2.5e-15 of a row's norm at most; 1e-12 against a wrong reflection's whole size).
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    const Eigen::MatrixXd re = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
    for (int i = 0; i < cols; ++i) {
      const double sign = (r(i, i) < 0) == (re(i, i) < 0) ? 1.0 : -1.0;
      EXPECT_LE((sign * r.row(i) - re.row(i)).norm(), 1e-12 * re.row(i).norm()) << i;
    }
  }
}

// Fewer rows than columns (a short profile), a zero column and an exact copy (a held or
// absent parameter, two parameters with the same effect): R^T R is still A^T A, the zero
// column's diagonal exactly 0 and the copy's at the rounding floor of its column (measured
// 2.6e-16 of the column's norm; asserted below 1e-14).
TEST(TriangularFactor, ShortAndRankDeficientBlocks) {
  const Eigen::MatrixXd shortblock = Block(5, 8, 1);
  ExpectGram(shortblock, FactorOf(shortblock));
  Eigen::MatrixXd a = Block(300, 6, 2);
  a.col(2).setZero();
  a.col(4) = a.col(1);
  const Eigen::MatrixXd r = FactorOf(a);
  ExpectGram(a, r);
  EXPECT_EQ(r(2, 2), 0.0);
  EXPECT_LT(std::abs(r(4, 4)), 1e-14 * a.col(4).norm());
}

// Rows scaled on the way in, and two factors folded into one: the factor of all the rows.
TEST(TriangularFactor, ScaledRowsAndFoldedFactors) {
  const Eigen::MatrixXd a = Block(200, 7, 4), b = Block(90, 7, 5);
  const Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(7, 0.5, 3.5);
  TriangularFactor f(7);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = a;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) f.AddRow(rows.row(i).data(), s.data());
  ExpectGram(a * s.asDiagonal(), f.R());
  TriangularFactor g(7);
  g.AddRows(FactorOf(a));
  g.AddRows(FactorOf(b));
  Eigen::MatrixXd ab(290, 7);
  ab << a, b;
  ExpectGram(ab, g.R());
}

}  // namespace
}  // namespace lpcal
