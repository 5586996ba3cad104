#include "solver/compressed_cost.h"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <vector>

namespace lpcal {
namespace {

// A cost of n residuals over blocks of 4 and 3 numbers with a given J (row-major per block)
// and r: the inner block whose compressed form is tested. Column 2 of the first block is a
// copy of column 0 and column 1 of the second block is zero (rank-deficient, as a held or
// absent intrinsic's column is).
class FixedCost : public ceres::SizedCostFunction<ceres::DYNAMIC, 4, 3> {
 public:
  FixedCost(int n, unsigned seed) : j0_(n, 4), j1_(n, 3), r_(n) {
    set_num_residuals(n);
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 4; ++c) j0_(i, c) = g(rng) * (c + 1);  // unequal column scales
      j0_(i, 2) = j0_(i, 0);
      for (int c = 0; c < 3; ++c) j1_(i, c) = c == 1 ? 0.0 : 1e3 * g(rng);
      r_(i) = 0.01 * g(rng);
    }
  }
  bool Evaluate(double const* const* /*parameters*/, double* residuals,
                double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd>(residuals, r_.size()) = r_;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>(jacobians[0], r_.size(),
                                                                            4) = j0_;
    }
    if (jacobians && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jacobians[1], r_.size(),
                                                                            3) = j1_;
    }
    return true;
  }
  Eigen::MatrixXd j0_, j1_;
  Eigen::VectorXd r_;
};

// The compressed block's products against the full block's, computed directly: J~^T J~ =
// J^T J over the active columns (zero in the held ones), J~^T r~ = J^T r, |r~|^2 = |r|^2.
// Tolerance: 1e-12 relative to the products' scale (|J|^2 ~ 1e6 n): the LDL^T reproduces G
// to a few ulp of its largest entries (Eigen's pivoted LDL^T is backward stable).
TEST(CompressedCost, ReproducesTheNormalEquationsOfTheFullBlock) {
  const int n = 650;
  auto* inner = new FixedCost(n, 7);
  const Eigen::MatrixXd j0 = inner->j0_, j1 = inner->j1_;
  const Eigen::VectorXd r = inner->r_;
  // Column 3 of block 0 held (a SubsetManifold's fixed index).
  const CompressedCost cost(inner, {{3}, {}});
  ASSERT_EQ(cost.num_residuals(), 4 + 3 - 1 + 1);
  const int rows = cost.num_residuals();
  double x0[4] = {0, 0, 0, 0}, x1[3] = {0, 0, 0};
  const double* params[2] = {x0, x1};
  std::vector<double> rc(rows), jc0(rows * 4), jc1(rows * 3);
  double* jac[2] = {jc0.data(), jc1.data()};
  ASSERT_TRUE(cost.Evaluate(params, rc.data(), jac));

  Eigen::MatrixXd J(n, 7), Jc(rows, 7);
  J << j0, j1;
  J.col(3).setZero();  // the held column: no part in the products
  Jc << Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>(jc0.data(), rows, 4),
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jc1.data(), rows, 3);
  const Eigen::Map<Eigen::VectorXd> r_c(rc.data(), rows);
  const double scale = (J.transpose() * J).cwiseAbs().maxCoeff();
  EXPECT_LT(((Jc.transpose() * Jc) - J.transpose() * J).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LT((Jc.transpose() * r_c - J.transpose() * r).cwiseAbs().maxCoeff(),
            1e-12 * std::sqrt(scale * r.squaredNorm()));
  EXPECT_NEAR(r_c.squaredNorm(), r.squaredNorm(), 1e-12 * r.squaredNorm());
  EXPECT_EQ(Jc.col(3).cwiseAbs().maxCoeff(), 0.0);

  // Without Jacobians: the same cost, (|r|, 0, ...).
  std::vector<double> rn(rows);
  ASSERT_TRUE(cost.Evaluate(params, rn.data(), nullptr));
  EXPECT_DOUBLE_EQ(rn[0], r.norm());
  for (int i = 1; i < rows; ++i) EXPECT_EQ(rn[i], 0.0);
}

}  // namespace
}  // namespace lpcal
