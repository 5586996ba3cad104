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
#include <memory>
#include <vector>

#include "solver/calibration_options.h"
#include "solver/observations.h"
#include "solver/types.h"

namespace lpcal {

//
// Per-point scale (Huber in the detection form's final stage, detection_px > 0): a point's
// residual is the detection noise through its slope, s_i (v_i - v^_i) with std sigma_v |s_i|,
// plus what the robot's error and the model leave (tau_j, mm, alike for the points of one
// profile j):
//   sigma_i = sqrt(sigma_v^2 s_i^2 + tau_j^2),   c_i = k sigma_i = sqrt((k sigma_v s_i)^2 + (k
//   tau_j)^2)
// (detection_px = k sigma_v, floor_mm = k tau; profile_floor_mm[j] = k tau_j when each profile
// has its own, ProfileResidualFloors). tau_j per profile, not one tau for all: a 6-axis arm's
// error differs from pose to pose (its residual floor 0.035-0.19 mm over the 15 scans of one
// simulated cell, docs/uncertainty.md), and with one tau Huber pulled up to 7 % of the points
// of the cells with the larger errors (those where the arm's error was largest, the robot's
// residuals taken for outliers) and p1's std came out 1.4x too large over 120 cells; with
// tau_j 0.84 (docs/uncertainty.md, "Over 120 cells"). A gross outlier stays beyond its c_i
// (the median of a profile's ~650 points does not follow a minority of them). |s_i| = |de/dv|
// ranges 0.3-0.8 mm/px between flats and groove walls: one c in mm clipped the wall points of a
// clean detection-only simulation far more often than the flat ones (1.3 % of all points beyond c =
// 3 sigma, against the 0.27 % of one Gaussian), and c |s_i| alone (tau = 0) clipped the flat points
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
  // When set: k tau_j of each profile j of Observations::profiles (above), floor_mm for the
  // profiles it does not reach; shared by the copies (one per profile cost).
  std::shared_ptr<const std::vector<double>> profile_floor_mm;

  static PointLoss Squared() { return {}; }
  static PointLoss Huber(double c) { return Of(Kind::kHuber, c); }
  // Per-point: c_i = min(sqrt((detection_px s_i)^2 + floor_mm^2), cap_mm); c (itself at most
  // cap_mm) for a point without slope.
  static PointLoss Huber(double c, double detection_px, double floor_mm, double cap_mm) {
    PointLoss l = Of(Kind::kHuber, cap_mm > 0.0 ? std::min(c, cap_mm) : c);
    l.detection_px = detection_px;
    l.floor_mm = floor_mm;
    l.cap_mm = cap_mm;
    return l;
  }
  static PointLoss Cauchy(double c) { return Of(Kind::kCauchy, c); }
  static PointLoss Gated(double g) { return Of(Kind::kGated, g); }

  // The loss of the points of profile j (Observations::profiles[j]): floor_mm its own.
  PointLoss ForProfile(size_t j) const {
    PointLoss l = *this;
    l.profile_floor_mm.reset();
    if (profile_floor_mm && j < profile_floor_mm->size()) l.floor_mm = (*profile_floor_mm)[j];
    return l;
  }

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

  static PointLoss Of(Kind kind, double scale) {
    PointLoss l;
    l.kind = kind;
    l.scale = scale;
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
// exactly (the median of each point's own root: a continuous function of the residuals),
// over every k-th point (at most 1e5 of them); 0 when the detection noise alone already
// explains them. Points without a finite slope are left out.
double ResidualFloor(const std::vector<double>& e, const std::vector<double>& slopes,
                     double sigma_v);

// A profile needs this many points with a finite residual and slope for its own tau_j (its
// median then good to ~12 % (1.25 / sqrt(n)), against the factor k = 3 the loss puts on it).
constexpr size_t kMinProfileFloorPoints = 100;

// tau_j of each profile j of obs.profiles (the header): ResidualFloor over the profile's own
// points' detection residuals d_i = s_i (v_i - v^_i) (solver/profile_cost.h; `slopes` s_i and
// `roots` v^_i, one per point of obs, NaN: none); `fallback` for a profile with fewer than
// kMinProfileFloorPoints such points, or not among every profile_stride-th. Deterministic
// for any thread count.
std::vector<double> ProfileResidualFloors(const Observations& obs,
                                          const std::vector<double>& slopes,
                                          const std::vector<double>& roots, double sigma_v,
                                          double fallback, int profile_stride, int threads);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POINT_LOSS_H_
