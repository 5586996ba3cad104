// The gauge search (solver/gauge.h) on a Jacobian built by hand, whose singular values are
// known in closed form, and on a calibration with every parameter free.
#include "solver/gauge.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "small_simulation.h"
#include "solver/calibrate.h"
#include "solver/deviation.h"
#include "solver/observations.h"

namespace lpcal {
namespace {

// The near dependency's size: cV's column is Z_SZ's tilted by eps out of every other column.
constexpr double kEps = 2e-6;

// Columns on orthonormal basis vectors (each scaled differently: the search uses unit
// columns, so the scales must not matter), except
//   theta = RZ_SZ + RX_SZ and dU = f + dV (exact dependencies, as the model's algebra has),
//   cV = Z_SZ + eps w (w a basis vector no other column uses).
// With unit columns the blocks are orthogonal: each exact triple has Gram eigenvalues 2, 1, 0
// ((a, a, b) gives 1 +- c sqrt 2 with c = 1/sqrt 2), so s_1 = sqrt 2; the pair at angle phi,
// cos phi = 1 / sqrt(1 + eps^2), has s = sqrt(1 -+ cos phi); every other column s = 1.
Eigen::MatrixXd HandJacobian(ParamFlags* free) {
  const int m = 40;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, kNumParams);
  int next = 0;
  auto basis = [&](double scale) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
    e[next++] = scale;
    return e;
  };
  free->fill(true);
  (*free)[kSX] = (*free)[kSZ] = false;  // the sensor_xz scales: no column (image_v scans)
  for (int i = 0; i < kNumParams; ++i) {
    if (i == kTheta || i == kDU || i == kCV || i == kSX || i == kSZ) continue;
    J.col(i) = basis(std::pow(10.0, (i % 5) - 2));
  }
  J.col(kTheta) = 3.0 * (J.col(kRZSZ) / J.col(kRZSZ).norm() + J.col(kRXSZ) / J.col(kRXSZ).norm());
  J.col(kDU) = 0.01 * (J.col(kF) / J.col(kF).norm() + J.col(kDV) / J.col(kDV).norm());
  J.col(kCV) = 7.0 * (J.col(kZSZ) / J.col(kZSZ).norm() + kEps * basis(1.0));
  return J;
}

TEST(GaugeTest, HoldsTheNullDirectionsByHand) {
  ParamFlags free;
  const Eigen::MatrixXd J = HandJacobian(&free);
  const std::vector<GaugeHold> holds = FindGauge(J, free, 1e-8, 3e-4);
  ASSERT_EQ(holds.size(), 3u);
  // The two exact ones first (singular value 0 by hand; rounding leaves ~1e-16), theta and dU
  // by the fix order (identifiability.h); which comes first depends on the basis the SVD picks
  // for the plane of the two.
  const std::set<int> exact = {holds[0].param, holds[1].param};
  EXPECT_EQ(exact, (std::set<int>{kTheta, kDU}));
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(holds[k].null);
    EXPECT_LT(holds[k].relative, 1e-12);  // 4 orders below svd_threshold, 4 above rounding
  }
  // The near one: sqrt(1 - cos phi) / sqrt 2 of s_1 = sqrt 2, ~eps / 2.
  // 1 - 1/sqrt(1 + x) = x / (sqrt(1 + x) (sqrt(1 + x) + 1)), without the cancellation.
  const double x = kEps * kEps, q = std::sqrt(1.0 + x);
  const double expected = std::sqrt(x / (q * (q + 1.0))) / std::sqrt(2.0);
  EXPECT_EQ(holds[2].param, kCV);  // cV before Z_SZ: an intrinsic the optics' design gives
  EXPECT_FALSE(holds[2].null);
  EXPECT_NEAR(holds[2].relative, expected, 1e-6 * expected);  // SVD: ~eps_mach s_1, 3e-10
  ASSERT_EQ(holds[2].components.size(), 2u);  // cV and Z_SZ, each 1/sqrt 2 of the direction
  EXPECT_NEAR(std::abs(holds[2].components[0].second), std::sqrt(0.5), 1e-6);
}

TEST(GaugeTest, PreferredParametersAndThresholds) {
  ParamFlags free;
  const Eigen::MatrixXd J = HandJacobian(&free);
  // Held parameters preferred (the search at the solution): RZ_SZ and dV instead of theta and
  // dU; at gauge_threshold = svd_threshold the near direction (1e-6) is not held.
  const std::vector<GaugeHold> holds = FindGauge(J, free, 1e-8, 1e-8, {kRZSZ, kDV});
  ASSERT_EQ(holds.size(), 2u);
  EXPECT_EQ((std::set<int>{holds[0].param, holds[1].param}), (std::set<int>{kRZSZ, kDV}));
  EXPECT_TRUE(FindGauge(J, free, 1e-8, 0.0).empty());  // 0: no search
  ParamFlags fixed = free;                             // the dependencies fixed by the user
  fixed[kTheta] = fixed[kDU] = fixed[kCV] = false;
  EXPECT_TRUE(FindGauge(J, fixed, 1e-8, 3e-4).empty());
}

// Every parameter free (12 profiles a scan): the solve holds theta and dU (the algebra's null
// directions) and converges; theta has no std while the hand-eye rotation it trades with has
// one; the fit is as good as the truth on its own data. The default configuration holds
// nothing (the calibrate tests' numbers are those of a solve without holds).
TEST(GaugeTest, EverythingFreeHoldsThetaAndConverges) {
  SimulationOptions so = SmallSimulation("detection-only", 12);
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  o.optimize.fill(true);
  o.optimize[kSX] = o.optimize[kSZ] = false;  // image_v scans
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  EXPECT_TRUE(r.converged);
  std::set<int> null_held;
  for (const GaugeHold& h : r.gauge) {
    EXPECT_FALSE(r.optimized[h.param]);
    EXPECT_EQ(r.values[h.param], o.values[h.param]);  // held at its start value
    if (h.null) null_held.insert(h.param);
  }
  EXPECT_TRUE(null_held.count(kTheta));
  EXPECT_TRUE(null_held.count(kDU) || null_held.count(kDV));
  EXPECT_TRUE(std::isnan(r.covariance.Std(kTheta)));
  EXPECT_TRUE(std::isfinite(r.covariance.Std(kRZSZ)));
  bool named = false;
  for (const std::string& w : r.warnings) named |= w.rfind("theta held at its start value", 0) == 0;
  EXPECT_TRUE(named);
  const Observations obs = BuildObservations(sim.scans, o.clip, o.reduction);
  EXPECT_LE(r.dev_mm, ExactDev(obs, so.truth, o).dev_mm * 1.001);  // more freedom than the truth

  CalibrationOptions d;  // the defaults: theta, cU, cV, k2, dU, dV fixed
  d.lm.dev_every_iteration = false;
  EXPECT_TRUE(lpcal::Calibrate(sim.scans, d).gauge.empty());
}

}  // namespace
}  // namespace lpcal
