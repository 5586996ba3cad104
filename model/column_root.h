// The model's row for a column: where the model says column u sees the plate.
//
// For one robot pose (plate_from_sensor) and a column u, the pixels (u, v) triangulate to the
// points of one line in the laser plane (docs/model.md, steps 1-5); the height deviation along
// it,
//   e(v) = Ref_s(X_R, Y_R) - Z_R,   P_R = plate_from_sensor * P_S(u, v)      (eq. 12)
// is zero where that line meets the plate surface s. The model's row v^ is that zero, found by
// Newton's method from the detected row v0:
//   v <- v - e(v) / e'(v),   e' = de/dv by a Jet over v,
// until a step is below kColumnRootTolerancePx (the root is then v minus that step: Newton's
// error after it is ~ (e''/2e') step^2, ~1e-11 px with e''/e' of a few 1e-3 per px; the slope
// returned is e' at the last iterate, within 1e-4 px of the root). Measured on a simulated profile:
// 2 steps from detections within 0.08 px of the root, mostly 3 from 0.8 px. A step larger
// than kColumnRootMaxStepPx, a total move beyond kColumnRootReachPx, a slope below
// kColumnRootMinSlope mm/px or kColumnRootMaxSteps steps without convergence: no root (the
// caller falls back to the height residual). On this set-up the laser ray is at most ~22 deg
// from the plate's normal (10 deg tilt, 12 deg fan) and the groove walls are 53-61 deg steep,
// so the line never grazes the surface and e' stays ~0.4 mm/px.
//
// Warm start: Newton may start at a row `start` other than v0 (the root found at the last
// parameters, or one carried on from the columns before: solver/profile_cost.h, one step
// instead of two or three); the
// reach is still measured from the detection v0, so a warm start is held to the same window
// as a cold one (the caller starts again from v0 when a warm start finds no root).
//
// Used by the detection residual (solver/profile_cost.h), in double only: its derivative with
// respect to the parameters is the implicit one, dv^/dp = -(de/dp) / e' at v^.
#ifndef LPCAL_MODEL_COLUMN_ROOT_H_
#define LPCAL_MODEL_COLUMN_ROOT_H_

#include <ceres/jet.h>

#include <cmath>

#include "model/parameters.h"
#include "model/plate.h"
#include "model/pose.h"
#include "model/profilometer.h"
#include "model/transform_chain.h"

namespace lpcal {

constexpr double kColumnRootTolerancePx = 1e-4;
constexpr double kColumnRootMaxStepPx = 20.0;
constexpr double kColumnRootReachPx = 40.0;
constexpr double kColumnRootMinSlope = 1e-6;  // mm of height per px of v
constexpr int kColumnRootMaxSteps = 12;

struct ColumnRoot {
  bool found = false;
  double v = 0.0;      // v^ (px)
  double slope = 0.0;  // e'(v) at the last Newton iterate, within the tolerance of v^ (mm/px)
  int steps = 0;
};

// trig: SensorTrigOf(intrinsics), table: GrooveTable(plate), shared by the points of one
// evaluation.
inline ColumnRoot FindColumnRoot(const PlateGeometry& plate, const GrooveTable& table,
                                 const PlateSurface& surface, const double* intrinsics,
                                 const SensorTrig<double>& trig,
                                 const Rigid3<double>& plate_from_sensor, double u, double v0,
                                 double start) {
  using J1 = ceres::Jet<double, 1>;
  ColumnRoot root;
  double v = start;
  for (int step = 0; step < kColumnRootMaxSteps; ++step) {
    J1 p_s[3], p_r[3];
    SensorPointFromPixel(intrinsics, trig, J1(u), J1(v, 0), p_s);
    const Rigid3<double>& T = plate_from_sensor;
    for (int r = 0; r < 3; ++r) {
      p_r[r] = T.R[3 * r] * p_s[0] + T.R[3 * r + 1] * p_s[1] + T.R[3 * r + 2] * p_s[2] + T.t[r];
    }
    const J1 e = PlateDeviation(plate, table, p_r, surface);
    const double slope = e.v[0];
    if (!(std::abs(slope) >= kColumnRootMinSlope)) return root;
    const double dv = e.a / slope;
    if (!(std::abs(dv) <= kColumnRootMaxStepPx)) return root;
    v -= dv;
    if (!(std::abs(v - v0) <= kColumnRootReachPx)) return root;
    if (std::abs(dv) < kColumnRootTolerancePx) {
      root.found = true;
      root.v = v;
      root.slope = slope;
      root.steps = step + 1;
      return root;
    }
  }
  return root;
}

// Cold start: Newton from the detection itself.
inline ColumnRoot FindColumnRoot(const PlateGeometry& plate, const GrooveTable& table,
                                 const PlateSurface& surface, const double* intrinsics,
                                 const SensorTrig<double>& trig,
                                 const Rigid3<double>& plate_from_sensor, double u, double v0) {
  return FindColumnRoot(plate, table, surface, intrinsics, trig, plate_from_sensor, u, v0, v0);
}

inline ColumnRoot FindColumnRoot(const PlateGeometry& plate, const PlateSurface& surface,
                                 const double* intrinsics, const Rigid3<double>& plate_from_sensor,
                                 double u, double v0) {
  return FindColumnRoot(plate, GrooveTable(plate), surface, intrinsics, SensorTrigOf(intrinsics),
                        plate_from_sensor, u, v0);
}

}  // namespace lpcal

#endif  // LPCAL_MODEL_COLUMN_ROOT_H_
