// Robust loss per detected point, applied inside a profile's residual block.
//
// Ceres applies a LossFunction to the squared norm of a whole residual block; a block here is a
// profile of ~650 points, so a Ceres loss would weight profiles, not points. Instead each
// point's residual e is replaced by
//   r(e) = sign(e) sqrt(rho(e^2)),     so that   sum_i r_i^2 = sum_i rho(e_i^2),
// with dr/de exact: Gauss-Newton and Levenberg-Marquardt then see the robust cost itself.
//   squared:  rho(s) = s                                  r = e
//   Huber c:  rho(s) = s (s <= c^2), 2 c sqrt(s) - c^2     r = sign(e) sqrt(2 c |e| - c^2) beyond c
//             (C1 at |e| = c: r = c, dr/de = 1)
//   Cauchy c: rho(s) = c^2 ln(1 + s/c^2)                    r = sign(e) c sqrt(ln(1 + e^2/c^2)),
//             dr/de = e / (r (1 + e^2/c^2))   (-> 1 at e = 0; rho is C-infinity)
//             redescending: the influence rho'/2 = e / (1 + e^2/c^2) peaks at |e| = c and falls
//             as c^2/e, so a gross outlier 10 c off pulls a tenth as hard as under Huber c
//   gated g:  rho(s) = s (s < g^2), g^2                    r = sign(e) g beyond g (the paper's
//   gate)
// rho grows with |e| for each, so r is a monotone function of e and Gauss-Newton on r is
// well posed (for Cauchy, with u = e^2/c^2, J^T J holds (dr/de)^2 = u / ((1 + u)^2 ln(1 + u)) > 0).
#ifndef LPCAL_SOLVER_POINT_LOSS_H_
#define LPCAL_SOLVER_POINT_LOSS_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>

#include "solver/calibration_options.h"
#include "solver/types.h"

namespace lpcal {

//
// Per-point scale (Huber in the detection form's final stage, detection_px > 0): a point's
// residual is the detection noise through its slope, s_i (v_i - v^_i) with std sigma_v |s_i|,
// plus what the robot's per-scan error and the model leave (tau, mm, alike for every point):
//   sigma_i = sqrt(sigma_v^2 s_i^2 + tau^2),   c_i = k sigma_i = sqrt((k sigma_v s_i)^2 + (k
//   tau)^2)
// (detection_px = k sigma_v, floor_mm = k tau). |s_i| = |de/dv| ranges 0.3-0.8 mm/px between
// flats and groove walls: one c in mm clipped the wall points of a clean detection-only
// simulation far more often than the flat ones (1.3 % of all points beyond c = 3 sigma,
// against the 0.27 % of one Gaussian), and c |s_i| alone (tau = 0) clipped the flat points
// of a paper-robot simulation, whose residuals are mostly the robot's. A point without a
// slope keeps `scale`, c at the median slope. Every c_i is at most cap_mm (> 0; the final
// stage's: the gate's absolute maxDZ, gate.max_dz_mm: a residual beyond it is no measurement
// of the plate by the paper's own rule, eq. 17).
struct PointLoss {
  enum class Kind { kSquared, kHuber, kCauchy, kGated };
  Kind kind = Kind::kSquared;
  double scale = 0.0;         // Huber's or Cauchy's c, or the gate g (mm)
  double detection_px = 0.0;  // > 0: per-point scale (above): k sigma_v, px
  double floor_mm = 0.0;      // and k tau, mm
  double cap_mm = 0.0;        // > 0: the per-point c_i at most this (above)

  static PointLoss Squared() { return {}; }
  static PointLoss Huber(double c) { return {Kind::kHuber, c}; }
  // Per-point: c_i = min(sqrt((detection_px s_i)^2 + floor_mm^2), cap_mm); c (itself at most
  // cap_mm) for a point without slope.
  static PointLoss Huber(double c, double detection_px, double floor_mm, double cap_mm) {
    return {Kind::kHuber, cap_mm > 0.0 ? std::min(c, cap_mm) : c, detection_px, floor_mm, cap_mm};
  }
  static PointLoss Cauchy(double c) { return {Kind::kCauchy, c}; }
  static PointLoss Gated(double g) { return {Kind::kGated, g}; }

  // The loss of a point of slope s (mm per px; NaN: none).
  PointLoss AtSlope(double s) const {
    PointLoss l = *this;
    if (detection_px > 0.0 && std::isfinite(s)) {
      // sqrt(a^2 + b^2), not std::hypot: a and b are mm-sized (no overflow to guard against),
      // and hypot's library call took 2 % of a full-density calibration's CPU samples (it
      // is taken per point per evaluation).
      const double a = detection_px * s;
      l.scale = std::sqrt(a * a + floor_mm * floor_mm);
      if (cap_mm > 0.0) l.scale = std::min(l.scale, cap_mm);
    }
    return l;
  }

  // r(e) and dr/de.
  void Apply(double e, double* r, double* dr_de) const {
    const double a = std::abs(e);
    if (kind == Kind::kCauchy) {
      const double u = (e / scale) * (e / scale);
      const double root = std::sqrt(std::log1p(u));  // r / c
      if (!(root > 0.0)) {  // e == 0 (or below the rounding of u): r = e, dr/de = 1 there
        *r = e;
        *dr_de = 1.0;
        return;
      }
      *r = (e < 0.0 ? -scale : scale) * root;
      *dr_de = a / (scale * root * (1.0 + u));
      return;
    }
    if (kind == Kind::kSquared || a <= scale) {
      *r = e;
      *dr_de = 1.0;
      return;
    }
    const double sign = e < 0.0 ? -1.0 : 1.0;
    if (kind == Kind::kHuber) {
      const double root = std::sqrt(2.0 * scale * a - scale * scale);
      *r = sign * root;
      *dr_de = scale / root;
    } else {
      *r = sign * scale;
      *dr_de = 0.0;
    }
  }
  // rho(e^2) = r^2.
  double Rho(double e) const {
    double r, d;
    Apply(e, &r, &d);
    return r * r;
  }
};

// The loss solver.loss chooses for a stage: LM's coarse and blend stages. Its configured
// scale, or
// when that is <= 0 the automatic one, max(huber_min_scale_mm, factor * robust_sigma()),
// robust_sigma() called only then.
inline PointLoss ConfiguredLoss(const LmOptions& lm, const std::function<double()>& robust_sigma) {
  if (lm.loss == LossType::kNone) return PointLoss::Squared();
  const bool huber = lm.loss == LossType::kHuber;
  double scale = huber ? lm.huber_scale_mm : lm.cauchy_scale_mm;
  if (scale <= 0.0) {
    scale = std::max(lm.huber_min_scale_mm,
                     (huber ? lm.huber_auto_factor : lm.cauchy_auto_factor) * robust_sigma());
  }
  return huber ? PointLoss::Huber(scale) : PointLoss::Cauchy(scale);
}

// The final stage's loss when it is not gated (lm.final_stage_loss): Huber with the configured
// scale, or the automatic one as above at most cap_mm, or plain squares.
inline PointLoss FinalStageLoss(const LmOptions& lm, const std::function<double()>& robust_sigma,
                                double cap_mm) {
  if (lm.final_stage_loss != LossType::kHuber) return PointLoss::Squared();
  if (lm.huber_scale_mm > 0.0) return PointLoss::Huber(lm.huber_scale_mm);
  return PointLoss::Huber(
      std::min(cap_mm, std::max(lm.huber_min_scale_mm, lm.huber_auto_factor * robust_sigma())), 0.0,
      0.0, cap_mm);
}

// ResidualFloor works on at most this many points (below).
constexpr size_t kResidualFloorPoints = 100000;

// tau of the header's per-point scale: the tau >= 0 at which the residuals e_i, divided by
// sigma_i = sqrt(sigma_v^2 s_i^2 + tau^2), have the median |.| of a unit Gaussian (0.6745),
// by bisection (the median falls as tau grows) to 1e-4 of tau, over every k-th point (at most
// 1e5 of them); 0 when the detection noise alone already explains them. Points without a
// finite slope are left out.
double ResidualFloor(const std::vector<double>& e, const std::vector<double>& slopes,
                     double sigma_v);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POINT_LOSS_H_
