// The residual of one detected point, written once with templates (the reference form):
//
//   e(intrinsics, flange_from_sensor, base_from_plate) = Ref_b(X_R, Y_R) - Z_R
//   P_R = base_from_plate^-1 * base_from_flange * flange_from_sensor * P_S(u, v)
//
// Parameter blocks: intrinsics [12], flange_from_sensor [6] (X_SZ..RZ_SZ), base_from_plate
// [6] (X_BR..RZ_BR); residual [1] in mm. ProfileCost evaluates the same function for a whole
// profile at once and is tested against this functor.
//
// PointDetectionResidual is the detection form (solver/profile_cost.h) of the same point:
//   d = s (v - v^) + (s / e') e(p; u, v^),   v^ and e' from model/column_root.h at p's values
// the second term carries the Jets, so that dd/dp = (s / e') de/dp at v^ (the implicit
// derivative); its value is ~0.
#ifndef LPCAL_SOLVER_POINT_RESIDUAL_H_
#define LPCAL_SOLVER_POINT_RESIDUAL_H_

#include <ceres/autodiff_cost_function.h>

#include "model/column_root.h"
#include "model/parameters.h"
#include "model/scalar.h"
#include "model/transform_chain.h"

namespace lpcal {

struct PointResidual {
  PointResidual(const PlateGeometry& plate, const Rigid3<double>& base_from_flange, double u,
                double v, const PlateSurface& surface)
      : plate(plate), base_from_flange(base_from_flange), u(u), v(v), surface(surface) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* flange_from_sensor, const T* base_from_plate,
                  T* residual) const {
    T point_in_plate[3];
    PlatePointFromPixel(intrinsics, flange_from_sensor, base_from_plate, base_from_flange, T(u),
                        T(v), point_in_plate);
    residual[0] = PlateDeviation(plate, point_in_plate, surface);
    return true;
  }

  static ceres::CostFunction* Create(const PlateGeometry& plate,
                                     const Rigid3<double>& base_from_flange, double u, double v,
                                     const PlateSurface& surface) {
    return new ceres::AutoDiffCostFunction<PointResidual, 1, kNumIntrinsics, kPoseSize, kPoseSize>(
        new PointResidual(plate, base_from_flange, u, v, surface));
  }

  const PlateGeometry plate;
  const Rigid3<double> base_from_flange;
  const double u, v;
  const PlateSurface surface;
};

struct PointDetectionResidual {
  PointDetectionResidual(const PlateGeometry& plate, const Rigid3<double>& base_from_flange,
                         double u, double v, double scale, const PlateSurface& surface)
      : plate(plate),
        base_from_flange(base_from_flange),
        u(u),
        v(v),
        scale(scale),
        surface(surface) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* flange_from_sensor, const T* base_from_plate,
                  T* residual) const {
    double intr[kNumIntrinsics], he[kPoseSize], pl[kPoseSize];
    for (int k = 0; k < kNumIntrinsics; ++k) intr[k] = ScalarValue(intrinsics[k]);
    for (int k = 0; k < kPoseSize; ++k) {
      he[k] = ScalarValue(flange_from_sensor[k]);
      pl[k] = ScalarValue(base_from_plate[k]);
    }
    const ColumnRoot root =
        FindColumnRoot(plate, surface, intr, PlateFromSensor(he, pl, base_from_flange), u, v);
    if (!root.found) return false;
    T point_in_plate[3];
    PlatePointFromPixel(intrinsics, flange_from_sensor, base_from_plate, base_from_flange, T(u),
                        T(root.v), point_in_plate);
    residual[0] = T(scale * (v - root.v)) +
                  (scale / root.slope) * PlateDeviation(plate, point_in_plate, surface);
    return true;
  }

  static ceres::CostFunction* Create(const PlateGeometry& plate,
                                     const Rigid3<double>& base_from_flange, double u, double v,
                                     double scale, const PlateSurface& surface) {
    return new ceres::AutoDiffCostFunction<PointDetectionResidual, 1, kNumIntrinsics, kPoseSize,
                                           kPoseSize>(
        new PointDetectionResidual(plate, base_from_flange, u, v, scale, surface));
  }

  const PlateGeometry plate;
  const Rigid3<double> base_from_flange;
  const double u, v, scale;
  const PlateSurface surface;
};

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POINT_RESIDUAL_H_
