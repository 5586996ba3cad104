// The GUM budget (solver/gum_budget.h): sensitivity coefficients against central
// differences of the chain, and the combination against hand-computed numbers.
#include "solver/gum_budget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "model/simulator.h"
#include "model/transform_chain.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

struct Fixture {
  SimulationOutput sim = Simulate(SmallSimulation("detection-only", 4));
  CalibrationOptions options;
  Observations obs = BuildObservations(sim.scans, options.clip, options.reduction);
};

// A covariance over f alone, variance s2.
CovarianceEstimate OnlyF(double s2) {
  CovarianceEstimate c;
  c.computed = true;
  c.estimate = "robot";
  c.params = {kF};
  c.independent = c.robot = Eigen::MatrixXd::Constant(1, 1, s2);
  c.undetermined = {false};
  return c;
}

TEST(GumBudgetTest, SensitivitiesMatchCentralDifferences) {
  Fixture fx;
  const ParamVector p = PaperTruth();
  const GumBudget g = ComputeGumBudget(fx.sim.scans, fx.obs, p, OnlyF(0.0), fx.options);
  ASSERT_TRUE(g.computed);
  const Rigid3<double> base_from_flange =
      RigidFromPose(fx.sim.scans.scans[g.scan].poses[g.profile].data());
  auto point = [&](const ParamVector& q, double u, double v, int axis) {
    double out[3];
    PlatePointFromPixel(q.data() + kIntrinsicOffset, q.data() + kHandEyeOffset,
                        q.data() + kPlateOffset, base_from_flange, u, v, out);
    return out[axis];
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < kNumParams; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(p[i]));
      ParamVector a = p, b = p;
      a[i] += h;
      b[i] -= h;
      const double numeric =
          (point(a, g.u_px, g.v_px, axis) - point(b, g.u_px, g.v_px, axis)) / (2 * h);
      // Central differences are good to ~h^2 f''' plus rounding ~1e-16 |P| / h: 1e-6 of the
      // coefficient's scale (at least 1e-6 mm per unit) separates both from a wrong derivative.
      EXPECT_NEAR(g.c_param[axis][i], numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
          << ParamName(i) << " axis " << axis;
    }
    const double hu = 1e-4;
    EXPECT_NEAR(
        g.c_u[axis],
        (point(p, g.u_px + hu, g.v_px, axis) - point(p, g.u_px - hu, g.v_px, axis)) / (2 * hu),
        1e-7);
    EXPECT_NEAR(
        g.c_v[axis],
        (point(p, g.u_px, g.v_px + hu, axis) - point(p, g.u_px, g.v_px - hu, axis)) / (2 * hu),
        1e-7);
  }
}

// The robot alone: 0.1 mm per axis, Euclidean sqrt(3) x 0.1 = 0.173205 mm (Table 4's robot).
TEST(GumBudgetTest, RobotAloneIsTableFour) {
  Fixture fx;
  fx.options.uncertainty.u_robot_mm = 0.1;
  fx.options.uncertainty.u_robot_deg = 0.0;
  fx.options.uncertainty.u_jitter_mm = 0.0;
  fx.options.uncertainty.u_u_px = 0.0;
  fx.options.uncertainty.u_v_px = 0.0;
  const GumBudget g = ComputeGumBudget(fx.sim.scans, fx.obs, PaperTruth(), OnlyF(0.0), fx.options);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(g.robot[a], 0.1, 1e-15);
  EXPECT_NEAR(g.robot[3], 0.17320508075688773, 1e-15);
  EXPECT_NEAR(g.combined[3], 0.17320508075688773, 1e-15);
  EXPECT_EQ(g.detection[3], 0.0);
  EXPECT_EQ(g.transformation[3], 0.0);
}

// Every contribution at once against the eqs. 18-22 written out by hand: u_U 0.58 px,
// u_V 0.1 px, robot 0.1 mm (no rotation, no jitter), std(f) = 0.01 mm.
TEST(GumBudgetTest, CombinationByHand) {
  Fixture fx;
  UncertaintyOptions& u = fx.options.uncertainty;
  u.u_robot_mm = 0.1;
  u.u_robot_deg = 0.0;
  u.u_jitter_mm = 0.0;
  u.u_u_px = 0.58;
  u.u_v_px = 0.1;
  const GumBudget g = ComputeGumBudget(fx.sim.scans, fx.obs, PaperTruth(), OnlyF(1e-4), fx.options);
  EXPECT_FALSE(g.u_v_from_data);
  double sum = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double det2 = std::pow(0.58 * g.c_u[a], 2) + std::pow(0.1 * g.c_v[a], 2);
    const double tp2 = std::pow(0.01 * g.c_param[a][kF], 2);
    const double rob2 = 0.01;
    EXPECT_NEAR(g.detection[a], std::sqrt(det2), 1e-15);
    EXPECT_NEAR(g.transformation[a], std::sqrt(tp2), 1e-15);
    EXPECT_NEAR(g.combined[a], std::sqrt(det2 + tp2 + rob2), 1e-15);
    sum += det2 + tp2 + rob2;
  }
  EXPECT_NEAR(g.combined[3], std::sqrt(sum), 1e-15);
  // At the image centre v moves the point mostly in depth: ~0.44 mm/px at the mid-range
  // stand-off (MODEL-NOTES); 0.05 leaves room for the reference scan's tilt (up to 10 deg)
  // and is far below what a wrong sign or unit would give.
  EXPECT_NEAR(std::abs(g.c_v[2]), 0.44, 0.05);
}

}  // namespace
}  // namespace lpcal
