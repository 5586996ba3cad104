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
//   gated g:  rho(s) = s (s < g^2), g^2                    r = sign(e) g beyond g (the paper's
//   gate)
#ifndef LPCAL_SOLVER_POINT_LOSS_H_
#define LPCAL_SOLVER_POINT_LOSS_H_

#include <cmath>

namespace lpcal {

struct PointLoss {
  enum class Kind { kSquared, kHuber, kGated };
  Kind kind = Kind::kSquared;
  double scale = 0.0;  // Huber's c or the gate g (mm)

  static PointLoss Squared() { return {}; }
  static PointLoss Huber(double c) { return {Kind::kHuber, c}; }
  static PointLoss Gated(double g) { return {Kind::kGated, g}; }

  // r(e) and dr/de.
  void Apply(double e, double* r, double* dr_de) const {
    const double a = std::abs(e);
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

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POINT_LOSS_H_
