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
#include <functional>

#include "solver/calibration_options.h"
#include "solver/types.h"

namespace lpcal {

struct PointLoss {
  enum class Kind { kSquared, kHuber, kCauchy, kGated };
  Kind kind = Kind::kSquared;
  double scale = 0.0;  // Huber's or Cauchy's c, or the gate g (mm)

  static PointLoss Squared() { return {}; }
  static PointLoss Huber(double c) { return {Kind::kHuber, c}; }
  static PointLoss Cauchy(double c) { return {Kind::kCauchy, c}; }
  static PointLoss Gated(double g) { return {Kind::kGated, g}; }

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

// The loss solver.loss chooses for a stage: LM's coarse and blend stages (and its final
// stage when final_stage_gated is false). Its configured scale, or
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

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POINT_LOSS_H_
