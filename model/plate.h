// The grooved reference plate: its exact height Ref(x, y) (the paper's eqs. 13-14 as
// corrected in docs/model.md) and a C1 smooth approximation for derivative-based solvers.
//
// Frame {R}: origin at the plate's centre, top surface Z_R = 0, Z_R out of the plate.
// Round grooves run along both axes, every `pitch` mm: "x-grooves" have their axes parallel
// to Y_R at x = k*pitch, "y-grooves" parallel to X_R at y = k*pitch. The central ones (k = 0)
// have radius RC and depth HC, the others R and H. Groove k exists for
// |k|*pitch + w <= half the plate's size (so none cuts an edge), w = sqrt(r^2 - (r-h)^2).
//
// For one groove of radius r, depth h, at distance d from its axis, the "circle height"
//   c(d) = r - h - sqrt(r^2 - d^2)                          for d <= d_e
//   c(d) = c_e + c'(d_e) (d - d_e)  (C1 linear extension)   for d >  d_e
// where c(d_e) = c_e = kCircleExtension (2 mm) keeps the square root away from d = r.
// c < 0 inside the groove, c >= 0 outside it. With cx = c of the nearest x-groove and cy of
// the nearest y-groove:
//   Ref(x, y)    = min(0, cx, cy)                                   (exact; deepest wins)
//   Ref_b(x, y)  = smin_b(smin_b(cx, cy), 0)                         (smooth, blend width b)
// smin_b(a, c) is the quadratic smooth minimum: exact when |a - c| >= b, C1 everywhere, and
// min - b/4 <= smin_b <= min. Hence  Ref - b/2 <= Ref_b <= Ref  everywhere, and
// Ref - b/4 <= Ref_b away from groove crossings; Ref_b = Ref where every |c| >= b, i.e. outside
// a band of lateral width about b / slope (slopes 1.33 and 1.83) around each groove edge.
// The nearest-groove switch half-way between grooves is discontinuous in c, but there c >=
// c_e > 1.25 b, so Ref_b is unaffected as long as b <= kMaxBlendMm.
//
// Flatness: the top may bow by bow_mm (0 by default), the centre above the corners,
//   Z_bow(x, y) = bow_mm (1 - 2 (x^2 / Lx^2 + y^2 / Ly^2))
// (1 at the centre, 1/2 at the edges' middles, 0 at the corners), added to every surface
// above (the grooves cut into the bowed top). Its use: a measured bow stated, or its
// standard uncertainty as a type-B term (uncertainty.u_plate_flatness_mm, solver/covariance.h).
#ifndef LPCAL_MODEL_PLATE_H_
#define LPCAL_MODEL_PLATE_H_

#include <algorithm>
#include <cmath>
#include <string>

#include "model/scalar.h"

namespace lpcal {

constexpr double kCircleExtension = 2.0;  // mm, c_e above
constexpr double kMaxBlendMm = 1.5;       // largest allowed blend width b

struct PlateGeometry {
  double length_x = 320.0;       // mm along X_R
  double width_y = 240.0;        // mm along Y_R
  double pitch = 25.0;           // D
  double radius = 10.0;          // R
  double depth = 4.0;            // H
  double central_radius = 12.5;  // RC
  double central_depth = 6.5;    // HC
  double bow_mm = 0.0;           // the top's bow (the header's flatness term)

  // Empty if the geometry is usable, else what is wrong.
  std::string Check() const;

  double GrooveHalfWidth(bool central) const {
    const double r = central ? central_radius : radius;
    const double h = central ? central_depth : depth;
    return std::sqrt(r * r - (r - h) * (r - h));
  }
  // Largest groove index along x (grooves at x = k*pitch, |k| <= MaxIndexX()).
  int MaxIndexX() const { return MaxIndex(0.5 * length_x); }
  int MaxIndexY() const { return MaxIndex(0.5 * width_y); }
  bool Contains(double x, double y) const {
    return std::abs(x) <= 0.5 * length_x && std::abs(y) <= 0.5 * width_y;
  }

 private:
  int MaxIndex(double half) const {
    if (half < GrooveHalfWidth(true)) return -1;
    return std::max(0, static_cast<int>(std::floor((half - GrooveHalfWidth(false)) / pitch)));
  }
};

// What the groove formulas need that depends on the geometry alone, computed once for all
// the points of an evaluation: per groove kind r, h, root_e = sqrt(r^2 - d_e^2) = r - h - c_e,
// d_e and the extension's slope d_e / root_e, and the largest indices. (Taken at every point,
// they were six of a PlateHeight's seven square roots; docs/benchmarks.md, "A leaner
// kernel", has what dropping them saved.) The values are the same to the bit either way.
struct GrooveTable {
  struct Groove {
    double r = 0.0, h = 0.0, root_e = 0.0, d_e = 0.0, slope = 0.0;
  };
  Groove central, other;
  double pitch = 0.0;
  int max_index_x = -1, max_index_y = -1;
  explicit GrooveTable(const PlateGeometry& g)
      : central(Of(g.central_radius, g.central_depth)),
        other(Of(g.radius, g.depth)),
        pitch(g.pitch),
        max_index_x(g.MaxIndexX()),
        max_index_y(g.MaxIndexY()) {}

 private:
  static Groove Of(double r, double h) {
    Groove k;
    k.r = r;
    k.h = h;
    k.root_e = r - h - kCircleExtension;
    k.d_e = std::sqrt(r * r - k.root_e * k.root_e);
    k.slope = k.d_e / k.root_e;
    return k;
  }
};

// Circle height c of the groove nearest to coordinate a (x for x-grooves, y for y-grooves).
template <typename T>
T GrooveCircleHeight(const GrooveTable& table, const T& a, int max_index) {
  using std::sqrt;
  if (max_index < 0) return T(kCircleExtension + 1e3);  // no groove along this axis
  // The nearest index, half-way rounded away from zero as std::lround does, without its
  // library call (2 % of a full-density calibration's CPU samples); exactly half-way between
  // grooves c >= c_e either way (the header). q is held to +-(max_index + 1) first (NaN
  // too), so that the cast is defined.
  double q = ScalarValue(a) / table.pitch;
  const double reach = max_index + 1.0;
  if (!(std::abs(q) <= reach)) q = q < 0.0 ? -reach : reach;
  const long nearest = static_cast<long>(q + (q < 0.0 ? -0.5 : 0.5));
  const int k = static_cast<int>(std::clamp<long>(nearest, -max_index, max_index));
  const GrooveTable::Groove& groove = k == 0 ? table.central : table.other;
  const double r = groove.r, h = groove.h, d_e = groove.d_e;
  const T d = a - T(k * table.pitch);
  if (ScalarValue(d) * ScalarValue(d) < d_e * d_e) {
    return T(r - h) - sqrt(T(r * r) - d * d);
  }
  const T abs_d = ScalarValue(d) < 0.0 ? -d : d;  // |d| >= d_e > 0: smooth
  return T(kCircleExtension) + groove.slope * (abs_d - T(d_e));
}

// Quadratic smooth minimum: exact for |a - b| >= blend, C1, within blend/4 below min(a, b).
template <typename T>
T SmoothMin(const T& a, const T& b, double blend) {
  const double diff = ScalarValue(b) - ScalarValue(a);
  if (diff >= blend) return a;
  if (-diff >= blend) return b;
  const T h = T(0.5) + T(0.5 / blend) * (b - a);  // in (0, 1)
  return b + h * (a - b) - T(blend) * h * (T(1.0) - h);
}

// The bow's height Z_bow(x, y) (the header).
template <typename T>
T BowHeight(const PlateGeometry& g, const T& x, const T& y) {
  const double ax = 2.0 / (g.length_x * g.length_x), ay = 2.0 / (g.width_y * g.width_y);
  return T(g.bow_mm) * (T(1.0) - T(ax) * x * x - T(ay) * y * y);
}

// Ref_b(x, y) (with the bow); blend <= 0 gives the exact Ref. `table`: GrooveTable(g).
template <typename T>
T PlateHeight(const PlateGeometry& g, const GrooveTable& table, const T& x, const T& y,
              double blend) {
  const T cx = GrooveCircleHeight(table, x, table.max_index_x);
  const T cy = GrooveCircleHeight(table, y, table.max_index_y);
  T h;
  if (blend <= 0.0) {
    const T& m = ScalarValue(cx) < ScalarValue(cy) ? cx : cy;
    h = ScalarValue(m) < 0.0 ? m : T(0.0);
  } else {
    h = SmoothMin(SmoothMin(cx, cy, blend), T(0.0), blend);
  }
  if (g.bow_mm != 0.0) h += BowHeight(g, x, y);  // none: the flat plate to the last bit
  return h;
}

template <typename T>
T PlateHeight(const PlateGeometry& g, const T& x, const T& y, double blend) {
  return PlateHeight(g, GrooveTable(g), x, y, blend);
}

// The coarse surface for the first stages of a fit from far initial values: each groove
// profile p(d) = min(0, c(d)) box-blurred over +-blur mm, the two axes added:
//   P(a) = 1/(2 s) * integral_{a-s}^{a+s} p,      Ref_s(x, y) = P_x(x) + P_y(y).
// With s = pitch / 2 the evenly spaced grooves blur to a constant and only the larger central
// grooves remain: a basin as wide as the plate's central trough, with no aliasing to a
// neighbouring groove. P is C1 (P' = (p(a+s) - p(a-s)) / 2s) and exact in closed form:
// int_0^t p = (r-h) t - (t sqrt(r^2 - t^2) + r^2 asin(t/r)) / 2 for |t| <= w.
template <typename T>
T BlurredGrooveProfile(const PlateGeometry& g, const T& a, int max_index, double blur) {
  using std::asin;
  using std::sqrt;
  T sum(0.0);
  if (max_index < 0) return sum;
  const double av = ScalarValue(a);
  const double reach = blur + g.GrooveHalfWidth(true);
  const int k_lo = std::max(-max_index, static_cast<int>(std::ceil((av - reach) / g.pitch)));
  const int k_hi = std::min(max_index, static_cast<int>(std::floor((av + reach) / g.pitch)));
  for (int k = k_lo; k <= k_hi; ++k) {
    const bool central = (k == 0);
    const double r = central ? g.central_radius : g.radius;
    const double h = central ? g.central_depth : g.depth;
    const double w = g.GrooveHalfWidth(central);
    auto integral = [&](const T& t_raw) {  // int_0^clip(t) p
      const double tv = ScalarValue(t_raw);
      const T t = tv > w ? T(w) : (tv < -w ? T(-w) : t_raw);
      return T(r - h) * t - T(0.5) * (t * sqrt(T(r * r) - t * t) + T(r * r) * asin(t / r));
    };
    const T d = a - T(k * g.pitch);
    sum += integral(d + T(blur)) - integral(d - T(blur));
  }
  return sum / (2.0 * blur);
}

template <typename T>
T BlurredPlateHeight(const PlateGeometry& g, const T& x, const T& y, double blur) {
  T h = BlurredGrooveProfile(g, x, g.MaxIndexX(), blur) +
        BlurredGrooveProfile(g, y, g.MaxIndexY(), blur);
  if (g.bow_mm != 0.0) h += BowHeight(g, x, y);
  return h;
}

// Which surface a residual compares with: exact (both widths 0), smooth (blend > 0) or
// coarse (blur > 0).
struct PlateSurface {
  PlateSurface(double blend = 0.0) : blend_mm(blend) {}  // NOLINT: a blend width converts
  static PlateSurface Blurred(double blur) {
    PlateSurface s;
    s.blur_mm = blur;
    return s;
  }
  double blend_mm = 0.0;
  double blur_mm = 0.0;
};

template <typename T>
T PlateHeight(const PlateGeometry& g, const GrooveTable& table, const T& x, const T& y,
              const PlateSurface& surface) {
  if (surface.blur_mm > 0.0) return BlurredPlateHeight(g, x, y, surface.blur_mm);
  return PlateHeight(g, table, x, y, surface.blend_mm);
}

template <typename T>
T PlateHeight(const PlateGeometry& g, const T& x, const T& y, const PlateSurface& surface) {
  return PlateHeight(g, GrooveTable(g), x, y, surface);
}

inline double ExactPlateHeight(const PlateGeometry& g, const GrooveTable& table, double x,
                               double y) {
  return PlateHeight<double>(g, table, x, y, 0.0);
}

inline double ExactPlateHeight(const PlateGeometry& g, double x, double y) {
  return ExactPlateHeight(g, GrooveTable(g), x, y);
}

}  // namespace lpcal

#endif  // LPCAL_MODEL_PLATE_H_
