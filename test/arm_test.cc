// The 6-axis arm (model/arm.h): forward kinematics against a hand computation, the inverse
// against it, and the simulator's arm: nothing added with no errors, tenths of a millimetre
// with the default ones.
#include "model/arm.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "model/simulator.h"

namespace lpcal {
namespace {

// At q = 0, frame by frame (T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)):
//   o1 = (260, 0, 675), x1 = X, y1 = -Z, z1 = Y                (Rx(-90))
//   joint 2's zero -90: x2 = Z, y2 = X, z2 = Y, o2 = o1 + 680 Z = (260, 0, 1355): the upper
//   arm straight up; o3 = o2 + 35 x2 = (260, 0, 1390), x3 = Z, y3 = -Y, z3 = X
//   o4 = o3 + 670 z3 = (930, 0, 1390), x4 = Z, y4 = X, z4 = Y; x5 = Z, y5 = -Y, z5 = X
//   o6 = o5 + 158 z5 = (1088, 0, 1390): the forearm and the flange horizontal along X_B,
//   the flange's x up: R = [x6 y6 z6] = [[0, 0, 1], [0, -1, 0], [1, 0, 0]].
TEST(ArmTest, ForwardKinematicsByHand) {
  const Arm arm = GenericArm();
  const Rigid3<double> T = ForwardKinematics(arm, JointAngles{});
  const double t[3] = {1088.0, 0.0, 1390.0};
  const double R[9] = {0, 0, 1, 0, -1, 0, 1, 0, 0};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(T.t[k], t[k], 1e-9);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(T.R[k], R[k], 1e-12);
  // Joint 1 at 90 deg turns the whole arm about Z_B: the flange at (0, 1088, 1390).
  const Rigid3<double> T1 = ForwardKinematics(arm, JointAngles{90, 0, 0, 0, 0, 0});
  EXPECT_NEAR(T1.t[0], 0.0, 1e-9);
  EXPECT_NEAR(T1.t[1], 1088.0, 1e-9);
  EXPECT_NEAR(T1.t[2], 1390.0, 1e-9);
  // Joint 5 at 90 deg: in frame 4 (x4 = Z, y4 = X, z4 = Y) Rz(90) takes x to y4 = X and y to
  // -x4 = -Z, then Rx(-90) makes z5 that -Z: the flange points down, 158 mm below the wrist
  // centre (930, 0, 1390).
  const Rigid3<double> T5 = ForwardKinematics(arm, JointAngles{0, 0, 0, 0, 90, 0});
  EXPECT_NEAR(T5.t[0], 930.0, 1e-9);
  EXPECT_NEAR(T5.t[1], 0.0, 1e-9);
  EXPECT_NEAR(T5.t[2], 1232.0, 1e-9);
  EXPECT_NEAR(T5.R[8], -1.0, 1e-12);  // z6 . Z_B
}

TEST(ArmTest, InverseKinematicsReachesThePose) {
  const Arm arm = GenericArm();
  const JointAngles known = {80.0, -20.0, 35.0, 10.0, 55.0, -30.0};
  const Rigid3<double> target = ForwardKinematics(arm, known);
  JointAngles q = {85.0, -40.0, 40.0, 0.0, 60.0, 0.0};  // the simulator's seed
  ASSERT_TRUE(InverseKinematics(arm, target, &q));
  const Rigid3<double> T = ForwardKinematics(arm, q);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(T.t[k], target.t[k], 1e-8);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(T.R[k], target.R[k], 1e-10);
}

// The largest flange translation error between the recorded (planned) and the true poses.
double LargestPoseError(const SimulationOutput& sim) {
  double worst = 0.0;
  for (size_t s = 0; s < sim.true_poses.size(); ++s) {
    for (size_t i = 0; i < sim.true_poses[s].size(); ++i) {
      const Rigid3<double>& a = sim.true_poses[s][i];
      const Rigid3<double>& b = sim.scans.scans[s].base_from_flange[i];
      worst = std::max(worst, std::hypot(a.t[0] - b.t[0], a.t[1] - b.t[1], a.t[2] - b.t[2]));
    }
  }
  return worst;
}

TEST(ArmTest, SimulatedArmErrors) {
  SimulationOptions o = PresetOptions("arm");
  o.profiles_per_scan = 4;
  o.step_mm = 40.0;
  o.sigma_v_px = 0.0;
  // No errors: the controller's solution put back through the same kinematics, to the
  // inverse's tolerance (1e-9 mm).
  o.arm_errors = ArmErrors{0.0, 0.0, 0.0, 0.0};
  EXPECT_LT(LargestPoseError(Simulate(o)), 1e-8);
  // The default errors: a 0.01 deg joint offset moves the flange ~1.3 m out by 0.23 mm, a
  // link 0.1 mm; over six joints and twelve lengths the flange ends a few tenths of a
  // millimetre off (the independent arm: 0.2-0.5 mm). An order of magnitude either way
  // would be a units error.
  o.arm_errors = ArmErrors{};
  o.arm_cell_seed = 5;
  const double worst = LargestPoseError(Simulate(o));
  std::printf("largest flange error with the default arm errors: %.3f mm\n", worst);
  EXPECT_GT(worst, 0.05);
  EXPECT_LT(worst, 3.0);
  // Another cell, other errors; the same cell, the same.
  SimulationOptions other = o;
  other.arm_cell_seed = 6;
  EXPECT_NE(LargestPoseError(Simulate(other)), worst);
  EXPECT_EQ(LargestPoseError(Simulate(o)), worst);
}

// The flange's error Jacobian (model/arm.h) and ArmErrorStd against a Monte Carlo of the
// simulator's own draws: arms perturbed by PerturbedArm (and the joints by their noise), the
// sensor origin's displacement and the rotation vector at two poses of one scan 100 mm apart.
// The linear model's covariance A S A^T (S = diag(ArmErrorStd^2)) against the draws' sample
// covariance: every variance within 10 % (4000 draws: a variance's relative standard error is
// sqrt(2 / 4000) = 2.2 %, so 4.5 of them) and every other entry within 0.1 of the geometric
// mean of its two variances (a correlation's standard error is 1 / sqrt(4000) = 0.016: 6 of
// them; a rotation of the wrong sign against the translation, or a pose's own noise counted
// as shared, moves a correlation by its whole size). Measured: variances within 5.9 %,
// the rest within 0.053. The model's own linearization error is ~1e-4 relative. The
// two poses' translations are correlated > 0.5 (the arm's error is shared by the poses).
TEST(ArmTest, FlangeErrorJacobianIsTheDrawsCovariance) {
  const Arm nominal = GenericArm();
  const ArmErrors errors;                        // the defaults
  const double origin[3] = {112.0, 5.0, 220.0};  // a sensor's origin in the flange
  std::vector<Rigid3<double>> poses(2);
  for (int k = 0; k < 2; ++k) {
    const double pose[6] = {1100.0 + 100.0 * k, 300.0, -100.0, 180.0, 10.0, 0.0};
    poses[k] = RigidFromPose(pose);
  }
  std::vector<JointAngles> q;
  size_t failed = 0;
  ASSERT_TRUE(JointsAlongPoses(nominal, poses, kGenericArmBranch, &q, &failed));
  const std::array<double, kArmErrorParams> u = ArmErrorStd(errors);
  Eigen::Matrix<double, 12, kArmErrorParams> A;  // both poses' rows; joint noise per pose
  A.setZero();
  Eigen::Matrix<double, 12, 1> model_var;
  Eigen::Matrix<double, 6, kArmErrorParams, Eigen::RowMajor> Ak;
  Eigen::Matrix<double, 12, 12> model = Eigen::Matrix<double, 12, 12>::Zero();
  for (int k = 0; k < 2; ++k) {
    FlangeErrorJacobian(nominal, q[k], origin, Ak.data());
    for (int e = 0; e < kArmErrorParams; ++e) Ak.col(e) *= u[e];
    A.block<6, kArmErrorParams>(6 * k, 0) = Ak;
    // The joint noise is drawn apart per pose: its block adds to the pose's own entries only.
    model.block<6, 6>(6 * k, 6 * k) += Ak.rightCols(6) * Ak.rightCols(6).transpose();
  }
  model += A.leftCols(kArmCellErrors) * A.leftCols(kArmCellErrors).transpose();
  model_var = model.diagonal();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr int kDraws = 4000;
  Eigen::Matrix<double, 12, 12> sample = Eigen::Matrix<double, 12, 12>::Zero();
  for (int d = 0; d < kDraws; ++d) {
    const Arm arm = PerturbedArm(nominal, errors, rng);
    Eigen::Matrix<double, 12, 1> eta;
    for (int k = 0; k < 2; ++k) {
      JointAngles at = q[k];
      for (double& a : at) a += errors.joint_noise_deg * normal(rng);
      const Rigid3<double> T0 = ForwardKinematics(nominal, q[k]);
      const Rigid3<double> T = ForwardKinematics(arm, at);
      double o0[3], o1[3];
      Apply(T0, origin, o0);
      Apply(T, origin, o1);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R0(T0.R), R1(T.R);
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(R1 * R0.transpose()));
      for (int i = 0; i < 3; ++i) eta[6 * k + i] = o1[i] - o0[i];
      eta.segment<3>(6 * k + 3) = aa.angle() * aa.axis();
    }
    sample += eta * eta.transpose() / kDraws;
  }
  double worst_var = 0.0, worst_corr = 0.0;
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(sample(i, i), model_var[i], 0.10 * model_var[i]) << "entry " << i;
    worst_var = std::max(worst_var, std::abs(sample(i, i) / model_var[i] - 1.0));
    for (int j = 0; j < i; ++j) {
      const double g = std::sqrt(model_var[i] * model_var[j]);
      EXPECT_NEAR(sample(i, j), model(i, j), 0.10 * g) << "entry " << i << ", " << j;
      worst_corr = std::max(worst_corr, std::abs(sample(i, j) - model(i, j)) / g);
    }
  }
  std::printf("variances within %.3f, correlations within %.3f\n", worst_var, worst_corr);
  for (int i = 0; i < 3; ++i) {  // the two poses' translations: the arm's shared error
    EXPECT_GT(model(i, 6 + i) / std::sqrt(model_var[i] * model_var[6 + i]), 0.5) << "axis " << i;
  }
  // The joints reproduce the poses (the inverse's tolerance).
  for (int k = 0; k < 2; ++k) {
    const Rigid3<double> T = ForwardKinematics(nominal, q[k]);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(T.t[i], poses[k].t[i], 1e-8);
  }
}

}  // namespace
}  // namespace lpcal
