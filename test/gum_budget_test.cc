// The GUM budget (solver/gum_budget.h): sensitivity coefficients against central
// differences of the chain, and the combination against hand-computed numbers.
#include "solver/gum_budget.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "model/arm.h"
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
  c.estimate = CovarianceType::kRobot;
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
  const Rigid3<double>& base_from_flange = fx.sim.scans.scans[g.scan].base_from_flange[g.profile];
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

// Every contribution at once, each computed here without the budget's own numbers: the
// sensitivities by central differences of the chain, the robot's rotation lever as the
// vector from the sensor's origin to the point in {R} (the sensor's origin taken through the
// poses), then the header's eqs. by hand. u_U 0.58 px, u_V 0.1 px, robot 0.1 mm and
// 0.01 deg, jitter 0.02 mm, std(f) 0.01 mm. The reference point is column 50 of the image
// centre's row, seen from the far stand-off's tilted scan (125 mm, rx +10 deg): the image
// centre itself lies at the sensor's origin, where neither the rotation nor f moves it.
TEST(GumBudgetTest, CombinationByHand) {
  Fixture fx;
  UncertaintyOptions& u = fx.options.uncertainty;
  u.u_robot_mm = 0.1;
  u.u_robot_deg = 0.01;
  u.u_jitter_mm = 0.02;
  u.u_u_px = 0.58;
  u.u_v_px = 0.1;
  const ParamVector p = PaperTruth();
  const SimulationOptions so = SmallSimulation("detection-only", 4);
  int far = -1;
  for (size_t k = 0; k < so.plan.size(); ++k) {
    if (so.plan[k].standoff_mm == 125.0 && so.plan[k].rx_deg == 10.0) far = static_cast<int>(k);
  }
  ASSERT_GE(far, 0);
  const GumBudget g =
      ComputeGumBudget(fx.sim.scans, fx.obs, p, OnlyF(1e-4), fx.options, far, 50.0, std::nan(""));
  ASSERT_EQ(g.u_px, 50.0);
  ASSERT_TRUE(g.computed);
  ASSERT_EQ(g.scan, far);
  EXPECT_FALSE(g.u_v_from_data);
  const Rigid3<double>& base_from_flange = fx.sim.scans.scans[g.scan].base_from_flange[g.profile];
  auto point = [&](const ParamVector& q, double pu, double pv) {
    std::array<double, 3> out;
    PlatePointFromPixel(q.data() + kIntrinsicOffset, q.data() + kHandEyeOffset,
                        q.data() + kPlateOffset, base_from_flange, pu, pv, out.data());
    return out;
  };
  const double hu = 1e-4, hf = 1e-6;
  ParamVector f_up = p, f_down = p;
  f_up[kF] += hf;
  f_down[kF] -= hf;
  const auto p0 = point(p, g.u_px, g.v_px);
  const auto u_up = point(p, g.u_px + hu, g.v_px), u_down = point(p, g.u_px - hu, g.v_px);
  const auto v_up = point(p, g.u_px, g.v_px + hu), v_down = point(p, g.u_px, g.v_px - hu);
  const auto fp = point(f_up, g.u_px, g.v_px), fm = point(f_down, g.u_px, g.v_px);
  // The sensor's origin in {R}: base_from_plate^-1 base_from_flange flange_from_sensor (0,0,0).
  const Rigid3<double> plate_from_sensor =
      Compose(Inverse(RigidFromPose(p.data() + kPlateOffset)),
              Compose(base_from_flange, RigidFromPose(p.data() + kHandEyeOffset)));
  double lever[3], l2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    lever[a] = p0[a] - plate_from_sensor.t[a];
    l2 += lever[a] * lever[a];
  }
  const double ur = 0.01 * kPi / 180.0;
  double sum_det = 0.0, sum_rob = 0.0, sum_tp = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double cu = (u_up[a] - u_down[a]) / (2 * hu);
    const double cv = (v_up[a] - v_down[a]) / (2 * hu);
    const double cf = (fp[a] - fm[a]) / (2 * hf);
    const double det2 = std::pow(0.58 * cu, 2) + std::pow(0.1 * cv, 2);
    const double tp2 = 1e-4 * cf * cf;
    // Translation, rotation about the sensor's origin (|omega x l|^2 on axis a), jitter.
    const double rob2 = 0.01 + ur * ur * (l2 - lever[a] * lever[a]) + 0.02 * 0.02;
    // Central differences are good to ~1e-8 of a coefficient here (SensitivitiesMatchCentral-
    // Differences), plus their rounding, ~1e-16 |P_R| / h < 1e-8 mm per unit: 1e-6 relative
    // and 1e-8 mm absolute separate that from a wrong term (a term on an axis that the pixel
    // or f does not move is 0 up to that rounding). The robot's term has no derivative in it:
    // only rounding (1e-12).
    EXPECT_NEAR(g.detection[a], std::sqrt(det2), 1e-6 * std::sqrt(det2) + 1e-8) << a;
    EXPECT_NEAR(g.transformation[a], std::sqrt(tp2), 1e-6 * std::sqrt(tp2) + 1e-8) << a;
    EXPECT_NEAR(g.robot[a], std::sqrt(rob2), 1e-12) << a;
    EXPECT_NEAR(g.combined[a], std::sqrt(det2 + tp2 + rob2),
                1e-6 * std::sqrt(det2 + tp2 + rob2) + 1e-8);
    sum_det += det2;
    sum_rob += rob2;
    sum_tp += tp2;
  }
  EXPECT_NEAR(g.robot[3], std::sqrt(sum_rob), 1e-12);
  EXPECT_GT(sum_tp, 1e-8);  // f moves the point here
  EXPECT_NEAR(g.combined[3], std::sqrt(sum_det + sum_rob + sum_tp),
              1e-6 * std::sqrt(sum_det + sum_rob + sum_tp));
  // The rotation term is there: without it the robot's Euclidean figure would be
  // sqrt(3 (0.01 + 0.0004)), below the budget's by far more than the tolerance (the lever is
  // ~25 mm: 2 u_r^2 |l|^2 ~ 4e-5 mm^2).
  EXPECT_GT(g.robot[3] - std::sqrt(3 * (0.01 + 0.0004)), 1e-5);
  // At the image centre v moves the point mostly in depth: ~0.44 mm/px at the mid-range
  // stand-off (docs/model.md); 0.05 leaves room for the reference scan's tilt (up to 10 deg)
  // and is far below what a wrong sign or unit would give.
  EXPECT_NEAR(std::abs(g.c_v[2]), 0.44, 0.05);
}

// The stated line (a fixed cU with u 1 px and the plate's pitch with u 0.01 mm): the point's
// total derivative with respect to each, directly (cU only) and through the fit's response S
// (here f moves by 2e-3 mm per px of cU and 0.05 mm per mm of pitch), the derivatives by
// central differences of the chain; the stated share of C (S u^2 S^T) is taken out of the
// transformation term, which keeps only its own 1e-4 mm^2.
TEST(GumBudgetTest, StatedLineByHand) {
  Fixture fx;
  UncertaintyOptions& u = fx.options.uncertainty;
  u.u_robot_mm = u.u_robot_deg = u.u_jitter_mm = u.u_u_px = 0.0;
  u.u_v_px = 0.0;
  const double k = 2e-3;  // df / dcU, mm per px
  // And the plate's pitch known to 0.01 mm, moving f by 0.05 mm per mm (no direct term: the
  // plate's geometry does not move a measured point).
  const double kp = 0.05, up = 0.01;
  const double stated_var = k * k + kp * kp * up * up;
  CovarianceEstimate c = OnlyF(1e-4 + stated_var);
  c.stated = Eigen::MatrixXd::Constant(1, 1, stated_var);
  c.stated_sensitivity = Eigen::MatrixXd::Zero(1, kNumParams + kNumPlateTolerances);
  c.stated_sensitivity(0, kCU) = k;
  c.stated_sensitivity(0, kNumParams) = kp;
  c.stated_u = Eigen::VectorXd::Zero(kNumParams + kNumPlateTolerances);
  c.stated_u[kCU] = 1.0;
  c.stated_u[kNumParams] = up;
  const ParamVector p = PaperTruth();
  const GumBudget g =
      ComputeGumBudget(fx.sim.scans, fx.obs, p, c, fx.options, -1, 50.0, std::nan(""));
  ASSERT_TRUE(g.computed);
  const Rigid3<double>& base_from_flange = fx.sim.scans.scans[g.scan].base_from_flange[g.profile];
  auto point = [&](const ParamVector& q) {
    std::array<double, 3> out;
    PlatePointFromPixel(q.data() + kIntrinsicOffset, q.data() + kHandEyeOffset,
                        q.data() + kPlateOffset, base_from_flange, g.u_px, g.v_px, out.data());
    return out;
  };
  const double hf = 1e-6, hc = 1e-4;
  ParamVector f_up = p, f_down = p, c_up = p, c_down = p;
  f_up[kF] += hf;
  f_down[kF] -= hf;
  c_up[kCU] += hc;
  c_down[kCU] -= hc;
  const auto fp = point(f_up), fm = point(f_down), cp = point(c_up), cm = point(c_down);
  double sum_st = 0.0, sum_tp = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double cf = (fp[a] - fm[a]) / (2 * hf);
    const double ccu = (cp[a] - cm[a]) / (2 * hc);
    const double st2 = std::pow(ccu + cf * k, 2) + std::pow(cf * kp * up, 2);  // u_cU = 1 px
    const double tp2 = 1e-4 * cf * cf;
    // Central differences: 1e-6 relative and 1e-8 mm absolute as in CombinationByHand.
    EXPECT_NEAR(g.stated[a], std::sqrt(st2), 1e-6 * std::sqrt(st2) + 1e-8) << a;
    EXPECT_NEAR(g.transformation[a], std::sqrt(tp2), 1e-6 * std::sqrt(tp2) + 1e-8) << a;
    EXPECT_NEAR(g.combined[a], std::sqrt(st2 + tp2), 1e-6 * std::sqrt(st2 + tp2) + 1e-8) << a;
    sum_st += st2;
    sum_tp += tp2;
  }
  EXPECT_NEAR(g.stated[3], std::sqrt(sum_st), 1e-6 * std::sqrt(sum_st));
  // cU moves the point along the line by ~0.09 mm/px (docs/model.md); the fit's response
  // through f must not be all of it, else the test would not see the direct term.
  EXPECT_GT(sum_st, 1e-4);
}

// The robot line under uncertainty.robot_model "arm" (solver/gum_budget.h) against a Monte
// Carlo of the simulator's own arm: arms drawn by PerturbedArm, joint noise per draw, the point
// at the reference pixel as the model computes it from the recorded (nominal) flange pose
// against where the drawn arm puts it; the rigid terms 0, so the robot line is the arm's
// alone. 4000 draws: a variance's relative standard error is 2.2 %, so 10 % is 4.5 of them
// (measured: variances within 3.3 %); a lever of the wrong sign or a rotation in degrees moves it
// by far more.
TEST(GumBudgetTest, ArmRobotLineIsTheDrawsSpread) {
  Fixture fx;
  const ParamVector p = PaperTruth();
  UncertaintyOptions& u = fx.options.uncertainty;
  u.robot_model = RobotErrorModel::kArm;
  u.u_robot_mm = u.u_robot_deg = u.u_jitter_mm = 0.0;
  const GumBudget g = ComputeGumBudget(fx.sim.scans, fx.obs, p, OnlyF(0.0), fx.options);
  ASSERT_TRUE(g.computed);
  EXPECT_TRUE(g.robot_arm);
  const Scan& scan = fx.sim.scans.scans[g.scan];
  const std::vector<Rigid3<double>> along(scan.base_from_flange.begin(),
                                          scan.base_from_flange.begin() + g.profile + 1);
  std::vector<JointAngles> q;
  size_t failed = 0;
  ASSERT_TRUE(JointsAlongPoses(u.arm, along, u.arm_branch, &q, &failed));
  const Rigid3<double>& recorded = along.back();
  auto point = [&](const Rigid3<double>& base_from_flange, double* out) {
    PlatePointFromPixel(p.data() + kIntrinsicOffset, p.data() + kHandEyeOffset,
                        p.data() + kPlateOffset, base_from_flange, g.u_px, g.v_px, out);
  };
  double at_recorded[3];
  point(recorded, at_recorded);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr int kDraws = 4000;
  std::array<double, 3> var{};
  for (int d = 0; d < kDraws; ++d) {
    const Arm arm = PerturbedArm(u.arm, u.arm_errors, rng);
    JointAngles at = q.back();
    for (double& a : at) a += u.arm_errors.joint_noise_deg * normal(rng);
    double moved[3];
    point(ForwardKinematics(arm, at), moved);
    for (int a = 0; a < 3; ++a) var[a] += std::pow(moved[a] - at_recorded[a], 2) / kDraws;
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(g.robot[a] * g.robot[a], var[a], 0.10 * var[a]) << "axis " << a;
    std::printf("axis %d: robot line %.4f mm, draws %.4f mm\n", a, g.robot[a], std::sqrt(var[a]));
  }
}

}  // namespace
}  // namespace lpcal
