#include "solver/compressed_cost.h"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <memory>
#include <random>
#include <vector>

#include "model/simulator.h"
#include "solver/calibration_options.h"
#include "solver/observations.h"
#include "solver/profile_cost.h"
#include "test/small_simulation.h"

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
// Tolerance: 1e-12 relative to the products' scale (|J|^2 ~ 1e6 n): Householder QR
// reproduces G to a few hundred ulp of its largest entries (backward stable).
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

// The twist form (compressed_cost.h): a profile of a simulation, 6 free intrinsics and both
// poses free (12 columns: more than the twist's 6), so Ceres gets 6 + 6 + 1 rows, whose
// products equal the full ProfileCost's over the active columns, J^T J, J^T r, |r|^2, in
// either residual form. With the hand-eye held (6 pose columns) the direct form: m + 1 rows.
// Tolerances: 1e-11 of the products' scale per entry (sqrt(G_ii G_jj)): measured 4.0e-15 at
// most for J^T J and 3.1e-16 for J^T r; the twist map T carries the poses' columns through
// one more product (|T| up to ~1e3 mm per rad against unit columns), so the room is wide; a
// wrong map or a missing column moves an entry by its whole size.
TEST(CompressedCost, TwistFormReproducesTheFullProfileBlock) {
  const SimulationOptions so = SmallSimulation("detection-only", 5);
  const SimulationOutput sim = Simulate(so);
  const Observations obs = BuildObservations(sim.scans, {}, {});
  ParamVector x = so.truth;
  x[kXSZ] += 0.2;  // off the optimum, as during a fit
  x[kRZBR] += 0.01;
  const double* params[3] = {x.data(), x.data() + kHandEyeOffset, x.data() + kPlateOffset};
  const CalibrationOptions defaults;
  std::vector<int> held_intr;
  for (int c = 0; c < kNumIntrinsics; ++c) {
    if (!defaults.optimize[kIntrinsicOffset + c]) held_intr.push_back(c);
  }
  const int m_intr = kNumIntrinsics - static_cast<int>(held_intr.size());
  ASSERT_EQ(m_intr, 6);
  for (const bool detection : {false, true}) {
    for (const bool hand_eye_held : {false, true}) {
      const ProfileObservation& po = obs.profiles[7];
      const int n = static_cast<int>(po.end - po.begin);
      std::vector<double> scales(n);
      const std::unique_ptr<ProfileCost> probe(
          ProfileCost::Of(obs, po, PlateGeometry(), PlateSurface(0.3)));
      probe->DetectionScales(params, scales.data());
      const double* s = detection ? scales.data() : nullptr;
      const std::unique_ptr<ProfileCost> full(
          ProfileCost::Of(obs, po, PlateGeometry(), PlateSurface(0.3), PointLoss::Huber(0.1), s));
      const std::vector<int> all = {0, 1, 2, 3, 4, 5};
      const CompressedCost cost(
          ProfileCost::Of(obs, po, PlateGeometry(), PlateSurface(0.3), PointLoss::Huber(0.1), s),
          {held_intr, hand_eye_held ? all : std::vector<int>{}, {}});
      const int rows = cost.num_residuals();
      EXPECT_EQ(rows, m_intr + 6 + 1);  // 6 pose columns either way: factored directly or as G
      EXPECT_EQ(cost.factored_columns(), m_intr + 6);
      EXPECT_EQ(cost.active_columns(), m_intr + (hand_eye_held ? 6 : 12));

      // The full block's J over every column, the held ones zeroed.
      std::vector<double> r(n), j0(n * kNumIntrinsics), j1(n * 6), j2(n * 6);
      double* jf[3] = {j0.data(), j1.data(), j2.data()};
      ASSERT_TRUE(full->Evaluate(params, r.data(), jf));
      Eigen::MatrixXd J(n, kNumParams);
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < kNumIntrinsics; ++c) J(i, c) = j0[i * kNumIntrinsics + c];
        for (int c = 0; c < 6; ++c) {
          J(i, kHandEyeOffset + c) = hand_eye_held ? 0.0 : j1[i * 6 + c];
          J(i, kPlateOffset + c) = j2[i * 6 + c];
        }
      }
      for (int c : held_intr) J.col(c).setZero();
      const Eigen::Map<Eigen::VectorXd> rv(r.data(), n);

      std::vector<double> rc(rows), c0(rows * kNumIntrinsics), c1(rows * 6), c2(rows * 6);
      double* jc[3] = {c0.data(), c1.data(), c2.data()};
      ASSERT_TRUE(cost.Evaluate(params, rc.data(), jc));
      Eigen::MatrixXd Jc(rows, kNumParams);
      for (int i = 0; i < rows; ++i) {
        for (int c = 0; c < kNumIntrinsics; ++c) Jc(i, c) = c0[i * kNumIntrinsics + c];
        for (int c = 0; c < 6; ++c) {
          Jc(i, kHandEyeOffset + c) = c1[i * 6 + c];
          Jc(i, kPlateOffset + c) = c2[i * 6 + c];
        }
      }
      const Eigen::Map<Eigen::VectorXd> rcv(rc.data(), rows);
      const Eigen::MatrixXd G = J.transpose() * J, Gc = Jc.transpose() * Jc;
      const double r2 = rv.squaredNorm();
      for (int a = 0; a < kNumParams; ++a) {
        for (int b = 0; b < kNumParams; ++b) {
          const double scale = std::sqrt(G(a, a) * G(b, b));
          EXPECT_LE(std::abs(Gc(a, b) - G(a, b)), 1e-11 * scale + 1e-300)
              << ParamName(a) << ", " << ParamName(b) << (detection ? " detection" : " height");
        }
        EXPECT_LE(std::abs((Jc.col(a).dot(rcv)) - J.col(a).dot(rv)),
                  1e-11 * std::sqrt(G(a, a) * r2) + 1e-300)
            << ParamName(a);
      }
      EXPECT_NEAR(rcv.squaredNorm(), r2, 1e-12 * r2);
    }
  }
}

// The slot a Jacobian evaluation leaves (solver/closing_step.h): the Gram matrix of the block
// Ceres receives, over ActiveParams() and r, against the full block's J^T J, J^T r and |r|^2
// computed directly (tolerances as in the test above), with the parameters and the points;
// an evaluation without Jacobians leaves no slot.
TEST(CompressedCost, SlotHoldsTheFullBlocksGramMatrix) {
  const SimulationOptions so = SmallSimulation("detection-only", 5);
  const SimulationOutput sim = Simulate(so);
  const Observations obs = BuildObservations(sim.scans, {}, {});
  ParamVector x = so.truth;
  x[kXSZ] += 0.2;
  x[kRZBR] += 0.01;
  const double* params[3] = {x.data(), x.data() + kHandEyeOffset, x.data() + kPlateOffset};
  const CalibrationOptions defaults;
  std::vector<int> held_intr;
  for (int c = 0; c < kNumIntrinsics; ++c) {
    if (!defaults.optimize[kIntrinsicOffset + c]) held_intr.push_back(c);
  }
  const ProfileObservation& po = obs.profiles[7];
  const int n = static_cast<int>(po.end - po.begin);
  const std::unique_ptr<ProfileCost> full(
      ProfileCost::Of(obs, po, PlateGeometry(), PlateSurface(0.3), PointLoss::Huber(0.1)));
  CompressedCost cost(
      ProfileCost::Of(obs, po, PlateGeometry(), PlateSurface(0.3), PointLoss::Huber(0.1)),
      {held_intr, {}, {}});
  BlockGram slot;
  cost.set_slot(&slot);
  const int rows = cost.num_residuals();
  std::vector<double> rc(rows), c0(rows * kNumIntrinsics), c1(rows * 6), c2(rows * 6);
  ASSERT_TRUE(cost.Evaluate(params, rc.data(), nullptr));
  EXPECT_FALSE(slot.set);
  double* jc[3] = {c0.data(), c1.data(), c2.data()};
  ASSERT_TRUE(cost.Evaluate(params, rc.data(), jc));
  ASSERT_TRUE(slot.set);
  EXPECT_EQ(slot.points, n);
  for (int k = 0; k < kNumParams; ++k) EXPECT_EQ(slot.at[k], x[k]) << ParamName(k);
  const std::vector<int> cols = cost.ActiveParams();
  const int m = static_cast<int>(cols.size());
  ASSERT_EQ(m, 6 + 12);
  ASSERT_EQ(slot.gram.size(), PackedSize(m + 1));
  std::vector<double> r(n), j0(n * kNumIntrinsics), j1(n * 6), j2(n * 6);
  double* jf[3] = {j0.data(), j1.data(), j2.data()};
  ASSERT_TRUE(full->Evaluate(params, r.data(), jf));
  Eigen::MatrixXd A(n, m + 1);  // [J over the active columns | r], directly
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < m; ++a) {
      const int k = cols[a];
      A(i, a) = k < kHandEyeOffset ? j0[i * kNumIntrinsics + k]
                : k < kPlateOffset ? j1[i * 6 + k - kHandEyeOffset]
                                   : j2[i * 6 + k - kPlateOffset];
    }
    A(i, m) = r[i];
  }
  const Eigen::MatrixXd G = A.transpose() * A;
  const Eigen::MatrixXd Gs = UnpackGram(slot.gram, m + 1);
  for (int a = 0; a <= m; ++a) {
    for (int b = 0; b <= m; ++b) {
      EXPECT_LE(std::abs(Gs(a, b) - G(a, b)), 1e-11 * std::sqrt(G(a, a) * G(b, b)) + 1e-300)
          << a << ", " << b;
    }
  }
}
}  // namespace
}  // namespace lpcal
