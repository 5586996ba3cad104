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

bool JointsAlongPoses(const Arm& arm, const std::vector<Rigid3<double>>& poses,
                      const ArmBranch& branch, std::vector<JointAngles>* q, size_t* failed) {
  q->clear();
  if (poses.empty()) return true;
  JointAngles at = {std::atan2(poses[0].t[1], poses[0].t[0]) / kDeg,
                    branch[0],
                    branch[1],
                    branch[2],
                    branch[3],
                    branch[4]};
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!InverseKinematics(arm, poses[i], &at)) {
      *failed = i;
      return false;
    }
    WrapJointAngles(&at);
    q->push_back(at);
  }
  return true;
}

std::array<double, kArmErrorParams> ArmErrorStd(const ArmErrors& errors) {
  std::array<double, kArmErrorParams> u{};
  for (int i = 0; i < 6; ++i) {
    u[4 * i] = errors.joint_offset_deg;
    u[4 * i + 1] = errors.link_mm;
    u[4 * i + 2] = errors.link_mm;
    u[4 * i + 3] = errors.twist_deg;
    u[kArmCellErrors + i] = errors.joint_noise_deg;
  }
  return u;
}

void FlangeErrorJacobian(const Arm& arm, const JointAngles& q, const double origin_in_flange[3],
                         double jacobian[6 * kArmErrorParams]) {
  constexpr double kStep = 1e-3;  // deg or mm (the header)
  const Rigid3<double> nominal = ForwardKinematics(arm, q);
  for (int k = 0; k < kArmErrorParams; ++k) {
    Rigid3<double> moved[2];
    for (int side = 0; side < 2; ++side) {
      const double h = side == 0 ? kStep : -kStep;
      Arm a = arm;
      JointAngles at = q;
      if (k < kArmCellErrors) {
        DhJoint& j = a[k / 4];
        double* field[4] = {&j.offset_deg, &j.a_mm, &j.d_mm, &j.alpha_deg};
        *field[k % 4] += h;
      } else {
        at[k - kArmCellErrors] += h;
      }
      moved[side] = ForwardKinematics(a, at);
    }
    double o[2][3];
    Apply(moved[0], origin_in_flange, o[0]);
    Apply(moved[1], origin_in_flange, o[1]);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Ru(moved[0].R),
        Rd(moved[1].R), R0(nominal.R);
    // d(R_moved R^T)/dh at h = 0 is the skew matrix of d(omega)/dh.
    const Eigen::Matrix3d dW = (Ru - Rd) * R0.transpose() / (2.0 * kStep);
    const double d[6] = {(o[0][0] - o[1][0]) / (2.0 * kStep), (o[0][1] - o[1][1]) / (2.0 * kStep),
                         (o[0][2] - o[1][2]) / (2.0 * kStep), 0.5 * (dW(2, 1) - dW(1, 2)),
                         0.5 * (dW(0, 2) - dW(2, 0)),         0.5 * (dW(1, 0) - dW(0, 1))};
    for (int row = 0; row < 6; ++row) jacobian[row * kArmErrorParams + k] = d[row];
  }
}

}  // namespace lpcal
