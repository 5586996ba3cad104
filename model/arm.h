// A 6-axis arm's kinematics, for simulating the robot's pose error as a real arm makes it
// (model/simulator.h, `arm`): joint zero offsets, link-length and twist errors drawn once per
// cell, and joint noise per pose, seen through the kinematics (so correlated across poses and
// varying with them), where lpcal's covariance assumes one rigid error per scan.
//
// Standard Denavit-Hartenberg, joint i (1..6) with angle q_i (deg):
//   T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i),   base_from_flange = T_1 T_2 ... T_6
// (Rz, Rx rotations, Tz, Tx translations; mm, deg). The base frame {B} is the arm's joint-1
// frame; the flange {Z} is frame 6 (z out of the flange).
//
// GenericArm(): a 6R arm with a spherical wrist proportioned like the common 16-kg arms of
// 1.6-1.8 m reach (shoulder offset a1 = 260 mm at height d1 = 675 mm, upper arm a2 = 680 mm,
// elbow offset a3 = 35 mm, forearm d4 = 670 mm, flange d6 = 158 mm); the paper's cell (the
// plate 1.15 m out and 0.24 m below {B}) lies well inside its reach.
//
// The robot controller commands a flange pose P: it solves q = IK_nominal(P) with its nominal
// kinematics and moves the joints there; the arm's true kinematics and the joint noise put the
// flange at FK_true(q + n). The recorded pose is P.
#ifndef LPCAL_MODEL_ARM_H_
#define LPCAL_MODEL_ARM_H_

#include <array>
#include <random>
#include <vector>

#include "model/pose.h"

namespace lpcal {

struct DhJoint {
  double a_mm = 0.0;
  double alpha_deg = 0.0;
  double d_mm = 0.0;
  double offset_deg = 0.0;  // the joint's zero
};

using Arm = std::array<DhJoint, 6>;
using JointAngles = std::array<double, 6>;  // deg

Arm GenericArm();

// base_from_flange at joint angles q (the header's product).
Rigid3<double> ForwardKinematics(const Arm& arm, const JointAngles& q);

// Joint angles whose flange pose is `target`, by damped Gauss-Newton from `*q` (the seed: the
// branch it converges to is the seed's); true when the position error is below 1e-9 mm and the
// rotation error below 1e-11 rad.
bool InverseKinematics(const Arm& arm, const Rigid3<double>& target, JointAngles* q);
// Each angle into [-180, 180] (the same pose).
void WrapJointAngles(JointAngles* q);

// The errors of one arm (standard deviations, drawn per joint).
struct ArmErrors {
  double joint_offset_deg = 0.01;   // zero offsets, once per cell
  double link_mm = 0.1;             // a_i and d_i, once per cell
  double twist_deg = 0.01;          // alpha_i, once per cell
  double joint_noise_deg = 0.0005;  // per pose
};

// The nominal arm with the per-cell errors drawn from `rng`.
Arm PerturbedArm(const Arm& nominal, const ArmErrors& errors, std::mt19937_64& rng);

// The inverse's branch along a scan: joints 2-6 of the first pose's seed (deg), joint 1 pointing
// at the flange (atan2(y, x)); each later pose's seed is the solution before it (the joints
// move continuously along a scan). The default: the generic arm's elbow up, wrist bent.
using ArmBranch = std::array<double, 5>;
constexpr ArmBranch kGenericArmBranch = {-40.0, 40.0, 0.0, 60.0, 0.0};

// The joint angles of each pose in order (the simulator's controller and the covariance's arm
// model, solver/covariance.h, alike); false at the first pose it cannot reach (`*failed` its
// index; `q` then holds the poses before it).
bool JointsAlongPoses(const Arm& arm, const std::vector<Rigid3<double>>& poses,
                      const ArmBranch& branch, std::vector<JointAngles>* q, size_t* failed);

// The arm's error parameters, in this order: per joint i = 1..6 its zero offset (deg), a_i (mm),
// d_i (mm) and alpha_i (deg) (the cell's, 24), then the six joint angles (deg, the noise of
// one pose).
constexpr int kArmCellErrors = 24;
constexpr int kArmErrorParams = kArmCellErrors + 6;
// Their standard deviations from `errors` (ArmErrors' meaning).
std::array<double, kArmErrorParams> ArmErrorStd(const ArmErrors& errors);

// How the flange's pose at joints q moves when an error parameter moves from `arm`'s value, as
// the rigid error the covariance takes (solver/covariance.h): rows 0-2 the displacement of the
// point `origin_in_flange` (mm, base axes; the sensor's origin), rows 3-5 the rotation vector
// of R_moved R^T (rad, base axes); column k per unit of error parameter k (row-major 6 x 30).
// Central differences of ForwardKinematics with 1e-3 steps: FK is a product of sines and
// cosines, so the truncation error is ~1e-7 relative (the step squared over 6).
void FlangeErrorJacobian(const Arm& arm, const JointAngles& q, const double origin_in_flange[3],
                         double jacobian[6 * kArmErrorParams]);

}  // namespace lpcal

#endif  // LPCAL_MODEL_ARM_H_
