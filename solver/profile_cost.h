// All residuals of one profile as one Ceres residual block (one robot pose per profile).
//
// Height form (no scales given; the coarse and wide stages):
//   e_i = Ref_b(X_R,i, Y_R,i) - Z_R,i,   i = 0 .. n-1     (PointResidual, per point)
//   r_i = sign(e_i) sqrt(rho(e_i^2))                        (the point's loss, point_loss.h)
//
// Detection form (per-point scales s_i given; the final stage). The noise of a detection is
// in its row v (u is an exact column index), and e_i takes the noisy v_i as exact: least
// squares of e are then biased (errors in variables), E[sum e^2] ~ sum e(v*)^2 +
// sigma_v^2 sum (de/dv)^2, whose second term shrinks as f and L grow (fewer mm per pixel);
// measured on detection-only simulations: f and L several of their std too high, growing as
// sigma_v^2. The detection form measures the deviation along v instead:
//   v^_i(p)   the model's row for column u_i (model/column_root.h): e(p; u_i, v^_i) = 0
//   d_i = s_i (v_i - v^_i(p)) + (s_i / e'_i) e(p; u_i, v^_i)       (the second term is the
//             Newton remainder at the root found: second order in Newton's last step)
//   dd_i/dp = (s_i / e'_i) de/dp at (u_i, v^_i),   e'_i = de/dv there     (implicit function)
//   r_i = sign(d_i) sqrt(rho_i(d_i^2))   (rho_i: the loss at point i's slope s_i: Huber's
//             per-point scale, solver/point_loss.h)
// The Jacobian's evaluation keeps the remainder (its Jets are evaluated at v^_i anyway); an
// evaluation of the residuals alone leaves it out, d_i = s_i (v_i - v^_i), and so costs one
// evaluation of the chain less per point (the final stage's three residual evaluations at full
// density 1.2 -> 0.9 s, docs/benchmarks.md). What that changes, measured on the full-density
// detection-only simulation (seed 1) in its final stage: the remainder's mean magnitude
// 3e-13 to 2e-12 mm (1e-14 at the last step), its largest 1.4e-8 mm (a groove corner of the
// 5 um blend, where e'' is large), and the cost it moves, sum d_i (remainder), 1e-12 to
// 3e-9 mm^2 — against a cost of 4,800 mm^2 and LM's function tolerance of 1e-9 of it
// (4.8e-6 mm^2): three orders of magnitude below any decision LM takes on it.
// d_i = s_i delta_i at the true parameters: linear in the detection noise delta_i, so the
// estimating equation has zero mean and the estimate no errors-in-variables bias. s_i = e'
// at the stage's start values (DetectionScales), fixed during the stage, makes d_i ~ e_i in
// millimetres (gate, Huber scale, DEV, covariance keep their units) and does not depend on
// the point's own noise (a weight that did would bring a bias back). A point whose root is
// not found (model/column_root.h), or whose scale is NaN, keeps the height form.
//
// Sensor-frame pairs (x_i, z_i) (sensor_xz scans): P_S,i = (0, sx x_i, sz z_i), the height
// form only (a factory-calibrated sensor's noise is along z, and e_i is already a distance
// along the plate's normal ~ z: no errors-in-variables term to remove); the Jacobian over
// the intrinsics has only the sx and sz columns, de/dsx = w^T R (0, x_i, 0), de/dsz =
// w^T R (0, 0, z_i).
//
// Blocks: intrinsics [14] (image_v: f .. dV; sensor_xz: sx, sz; the other columns 0),
// flange_from_sensor [6], base_from_plate [6]; n residuals (mm).
// The Jacobian is autodiff, composed by the chain rule at the frame boundary so that the
// Jets stay narrow:
//   plate_from_sensor(hand-eye, plate)   once per profile, Jet<12> over the 12 pose numbers;
//   P_S(intrinsics; u_i, v_i)            per point, dP_S/d(f .. dV) composed at the
//                                        normalized coordinates (SensorPointJacobian,
//                                        model/profilometer.h: a Jet<6> and a Jet<5>);
//   grad Ref_b(X_R, Y_R)                 per point, Jet<2>;
//   de/dintr = w^T R dP_S/dintr,   de/dpose = w^T (dR P_S + dt),   w = (dRef/dX, dRef/dY, -1).
// Twist form of the pose's derivatives. plate_from_sensor (R, t) moves with the 12 pose
// numbers only through its six degrees of freedom: dR/dk = [omega_k]x R (omega_k the axial
// vector of dR/dk R^T), so w^T (dR/dk P_S + dt/dk) = (R P_S x w) . omega_k + w . dt/dk and
//   J_pose,i = G_i T,   G_i = (R P_S,i x w_i, w_i)   (1 x 6, per point),
//                       T = [omega_k; dt/dk]_k       (6 x 12, once per profile),
// the rows of a profile's J over both poses span six columns, not twelve. Evaluate writes
// G_i T; EvaluateTwist returns G and T apart (solver/compressed_cost.h factors [J_intr | G | r]
// in place of [J_intr | J_pose | r], solver/covariance.h likewise: fewer columns).
// One block per profile is about 2x faster and 3x leaner than one per point at 4 M points.
//
// The detection form's roots v^_i are kept from one evaluation to the next (per point: the
// root and its slope e'): at the same parameters (Ceres evaluates an accepted step's point
// twice, its cost and then its Jacobian) they are reused as they are; at other parameters
// Newton starts from them (model/column_root.h, warm start). So an object is not to be
// evaluated from two threads at once (Ceres evaluates a block on one thread at a time).
//
// Newton's start. Along a profile the model's row v^(u) is smooth between groove edges (the
// laser plane meets a flat or a wall in a straight line, which the lens bends only slightly),
// and so is its shift between two parameter sets. Point i (column u) therefore starts, when
// the points before it are the columns u - 1 and u - 2 and had roots in this evaluation:
//   with its root kept (at other parameters): v_kept,i + 2 shift_(i-1) - shift_(i-2),
//             shift = v^ - v_kept (the shift carried on linearly);
//   without:  3 v^_(i-1) - 3 v^_(i-2) + v^_(i-3) (with u - 3 too), else 2 v^_(i-1) - v^_(i-2)
// — else from its kept root, else from its detection. The start is usually within Newton's
// tolerance of the root already, so one step (one evaluation of the chain) finds it, against
// two from the kept root (~0.05 px away after an LM step) and three from the detection (the
// noise, 0.1-0.8 px). Where the runs break (a groove edge between the columns) the start is
// as far off as the kept root's or the detection's and Newton takes its two or three steps;
// a start that loses the root falls back to the kept root, then the detection. Where the
// column's ray meets the plate once (on this set-up it does: model/column_root.h) the root
// is the same whatever the start, to Newton's error. Measured over a full-density calibration
// (docs/benchmarks.md, "Newton's start"): the chain's evaluations by all root searches
// 21.5 M -> 13.1 M (detection-only preset), 31.2 M -> 17.4 M (paper), 97 % of the roots
// found in one step.
#ifndef LPCAL_SOLVER_PROFILE_COST_H_
#define LPCAL_SOLVER_PROFILE_COST_H_

#include <ceres/cost_function.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "model/column_root.h"
#include "model/plate.h"
#include "model/pose.h"
#include "model/profilometer.h"
#include "solver/observations.h"
#include "solver/point_loss.h"
#include "solver/types.h"

namespace lpcal {

// The last three roots found in one evaluation of a profile, in point order: Newton's start
// for the next point (the header, "Newton's start"). [0] the latest; shift = v^ - the root
// kept at that point before (NaN: none kept).
struct RootTrail {
  int count = 0;
  double u[3] = {}, v[3] = {}, shift[3] = {};
  void Push(double u_new, double v_new, double shift_new) {
    for (int k = 2; k > 0; --k) u[k] = u[k - 1], v[k] = v[k - 1], shift[k] = shift[k - 1];
    u[0] = u_new, v[0] = v_new, shift[0] = shift_new;
    count = std::min(count + 1, 3);
  }
  // The start for column u (its kept root `kept`, NaN: none) from the columns u - 1, u - 2
  // (and u - 3) just before: kept + 2 shift[0] - shift[1], else 3 v[0] - 3 v[1] + v[2], else
  // 2 v[0] - v[1]; NaN if the trail does not reach u.
  double Start(double u_col, double kept) const {
    const bool two = count >= 2 && u_col - u[0] == 1.0 && u[0] - u[1] == 1.0;
    if (!two) return std::nan("");
    if (std::isfinite(kept) && std::isfinite(shift[0]) && std::isfinite(shift[1])) {
      return kept + 2.0 * shift[0] - shift[1];
    }
    if (count == 3 && u[1] - u[2] == 1.0) return 3.0 * v[0] - 3.0 * v[1] + v[2];
    return 2.0 * v[0] - v[1];
  }
};

class ProfileCost : public ceres::CostFunction {
 public:
  // u, v (and detection_scale, if given) point into storage that outlives the cost function.
  // detection_scale: nullptr for the height form, else s_i per point (the detection form).
  ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange, const uint16_t* u,
              const double* v, int num_points, const PlateSurface& surface,
              const PointLoss& loss = PointLoss::Squared(),
              const double* detection_scale = nullptr);

  // Sensor-frame pairs: x and z point into storage that outlives the cost function.
  struct SensorXz {
    const double* x;
    const double* z;
  };
  ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange, SensorXz points,
              int num_points, const PlateSurface& surface,
              const PointLoss& loss = PointLoss::Squared());
  // The cost of one profile of `obs` (either kind; detection_scale ignored for sensor_xz).
  static ProfileCost* Of(const Observations& obs, const ProfileObservation& profile,
                         const PlateGeometry& plate, const PlateSurface& surface,
                         const PointLoss& loss = PointLoss::Squared(),
                         const double* detection_scale = nullptr);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The twist form (the header): residuals (n), J over the intrinsics block (n x
  // kNumIntrinsics, row-major; nullptr: not wanted), the twist rows G (n x kTwistSize,
  // row-major) and T (kTwistSize x 2 kPoseSize, row-major: hand-eye columns, then plate), so
  // that J over [hand-eye | plate] = G T.
  static constexpr int kTwistSize = 6;
  bool EvaluateTwist(double const* const* parameters, double* residuals, double* j_intrinsics,
                     double* twist_rows, double* twist_map) const;

  // s_i = de/dv at the model's row v^_i for the parameters given (mm per px), NaN where no
  // root is found: the scales of the detection form. sensor_xz: s_i = de/dz (1; the weight
  // of the noise of z in the covariance, solver/covariance.h; no detection form).
  // A detection-form cost keeps the roots found here for its next evaluation (the header);
  // `roots` (if given) receives them, v^_i per point (NaN where none). Newton starts from the
  // roots kept, if any (WarmStart, or an evaluation before), else from the detections.
  void DetectionScales(double const* const* parameters, double* scales,
                       double* roots = nullptr) const;
  // The roots v^_i at `parameters` found elsewhere (DetectionScales of another cost of the
  // same points and surface), kept as this cost's own (detection form; else ignored).
  void KeepRoots(double const* const* parameters, const double* roots) const;
  // The roots kept (v^_i at the parameters of the last evaluation; NaN where none or none
  // kept: the height form) into `roots` (n values).
  void RootsKept(double* roots) const;
  // Roots found elsewhere as the start of the next evaluation's Newton (at parameters other
  // than those they were found at: a warm start, never reused as they are; detection form).
  void WarmStart(const float* roots) const;

 private:
  // Where point i is evaluated: its row, and d = offset + factor * e there (height form:
  // v_i, 0, 1; detection form: v^_i, s_i (v_i - v^_i), s_i / e'_i).
  struct DetectionRow {
    double v = 0.0;
    double offset = 0.0;
    double factor = 1.0;
    double slope = std::nan("");  // s_i (detection form), for a standardized loss
    bool rooted = false;          // the detection form at a root found
  };
  // Residuals and, where not nullptr, J over the intrinsics and the twist form's G and T.
  bool EvaluateRows(double const* const* parameters, double* residuals, double* j_intrinsics,
                    double* twist_rows, double* twist_map) const;
  // `reuse`: the parameters are those of the roots kept (the header).
  DetectionRow Row(const double* intrinsics, const SensorTrig<double>& trig,
                   const Rigid3<double>& plate_from_sensor, int i, bool reuse,
                   RootTrail* trail) const;
  // Point i's root at other parameters than the kept roots', from the start of the header's
  // "Newton's start" (the trail, its kept root or its detection); a start that loses the
  // root falls back to the next. Pushes the root found onto `trail`.
  ColumnRoot RootFromKept(const double* intrinsics, const SensorTrig<double>& trig,
                          const Rigid3<double>& plate_from_sensor, int i, RootTrail* trail) const;
  // Whether the roots kept are at `parameters`; keeps them as the roots' parameters from now.
  bool SameRootParameters(double const* const* parameters) const;

  const PlateGeometry plate_;
  const GrooveTable table_;  // GrooveTable(plate_)
  const Rigid3<double> base_from_flange_;
  const uint16_t* const u_;  // image_v (else nullptr)
  const double* const x_;    // sensor_xz (else nullptr)
  const double* const v_;    // v, or z
  const int n_;
  const PlateSurface surface_;
  const PointLoss loss_;
  const double* const scale_;
  // The roots kept (detection form; NaN: none) and the parameters they were found at.
  // (The slopes in float: they enter only the Jacobian's factor s_i / e'_i, to 6e-8, where
  // Newton's last iterate already leaves ~1e-7; 17 MB less at full density.)
  mutable std::vector<double> root_v_;
  mutable std::vector<float> root_slope_;
  mutable double root_parameters_[kNumIntrinsics + 2 * kPoseSize];
  mutable bool roots_kept_ = false;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PROFILE_COST_H_
