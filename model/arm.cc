#include "model/arm.h"

#include <Eigen/Dense>
#include <cmath>

namespace lpcal {

namespace {

constexpr double kDeg = kDegToRad;

// T_i of the header: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Rigid3<double> JointTransform(const DhJoint& j, double q_deg) {
  const double th = (q_deg + j.offset_deg) * kDeg, al = j.alpha_deg * kDeg;
  const double ct = std::cos(th), st = std::sin(th), ca = std::cos(al), sa = std::sin(al);
  Rigid3<double> T;
  const double R[9] = {ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca};
  for (int k = 0; k < 9; ++k) T.R[k] = R[k];
  T.t[0] = j.a_mm * ct;
  T.t[1] = j.a_mm * st;
  T.t[2] = j.d_mm;
  return T;
}

// The pose error target (-) current as 6 numbers: the translation (mm) and the rotation vector
// of R_target R_current^T (rad, base axes).
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3<double>& target, const Rigid3<double>& current) {
  Eigen::Matrix<double, 6, 1> e;
  for (int k = 0; k < 3; ++k) e[k] = target.t[k] - current.t[k];
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rt(target.R), Rc(current.R);
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(Rt * Rc.transpose()));
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

Arm GenericArm() {
  Arm arm;
  //        a (mm)  alpha (deg)  d (mm)  zero (deg)
  arm[0] = {260.0, -90.0, 675.0, 0.0};
  arm[1] = {680.0, 0.0, 0.0, -90.0};
  arm[2] = {35.0, -90.0, 0.0, 0.0};
  arm[3] = {0.0, 90.0, 670.0, 0.0};
  arm[4] = {0.0, -90.0, 0.0, 0.0};
  arm[5] = {0.0, 0.0, 158.0, 0.0};
  return arm;
}

Rigid3<double> ForwardKinematics(const Arm& arm, const JointAngles& q) {
  Rigid3<double> T = JointTransform(arm[0], q[0]);
  for (int i = 1; i < 6; ++i) T = Compose(T, JointTransform(arm[i], q[i]));
  return T;
}

bool InverseKinematics(const Arm& arm, const Rigid3<double>& target, JointAngles* q) {
  // Rotation errors weighed as 1 rad = 1000 mm (a flange-sized lever), so that both matter.
  constexpr double kLever = 1000.0, kStepDeg = 1e-6;
  auto weighted = [&](const JointAngles& at) {
    Eigen::Matrix<double, 6, 1> e = PoseError(target, ForwardKinematics(arm, at));
    e.tail<3>() *= kLever;
    return e;
  };
  Eigen::Matrix<double, 6, 1> e = weighted(*q);
  double lambda = 1e-3;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const Eigen::Matrix<double, 6, 1> raw = PoseError(target, ForwardKinematics(arm, *q));
    if (raw.head<3>().norm() < 1e-9 && raw.tail<3>().norm() < 1e-11) return true;
    Eigen::Matrix<double, 6, 6> J;  // de/dq (per deg), central differences
    for (int i = 0; i < 6; ++i) {
      JointAngles up = *q, down = *q;
      up[i] += kStepDeg;
      down[i] -= kStepDeg;
      J.col(i) = (weighted(up) - weighted(down)) / (2.0 * kStepDeg);
    }
    const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    for (int attempt = 0; attempt < 20; ++attempt) {
      Eigen::Matrix<double, 6, 6> A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(J.transpose() * e);
      JointAngles next = *q;
      for (int i = 0; i < 6; ++i) next[i] += step[i];
      const Eigen::Matrix<double, 6, 1> e_next = weighted(next);
      if (e_next.norm() < e.norm()) {
        *q = next;
        e = e_next;
        lambda = std::max(lambda / 10.0, 1e-12);
        break;
      }
      lambda *= 10.0;
    }
  }
  const Eigen::Matrix<double, 6, 1> raw = PoseError(target, ForwardKinematics(arm, *q));
  return raw.head<3>().norm() < 1e-9 && raw.tail<3>().norm() < 1e-11;
}

void WrapJointAngles(JointAngles* q) {
  for (double& a : *q) a = std::remainder(a, 360.0);
}

Arm PerturbedArm(const Arm& nominal, const ArmErrors& errors, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Arm arm = nominal;
  for (DhJoint& j : arm) {  // in a fixed order: the same cell for the same seed
    j.offset_deg += errors.joint_offset_deg * normal(rng);
    j.a_mm += errors.link_mm * normal(rng);
    j.d_mm += errors.link_mm * normal(rng);
    j.alpha_deg += errors.twist_deg * normal(rng);
  }
  return arm;
}

}  // namespace lpcal
