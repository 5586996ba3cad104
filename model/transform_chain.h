// The whole chain for one detected point (docs/model.md, steps 1-7; paper eqs. 1-12):
//
//   P_S = SensorPointFromPixel(intrinsics, u, v)                    (model/profilometer.h)
//         or (0, sx x, sz z) for a sensor-frame pair (x, z)          (SensorPointFromXz)
//   P_B = base_from_flange * flange_from_sensor * P_S               (eq. 10)
//   P_R = base_from_plate^-1 * P_B                                  (eq. 11)
//   e   = Ref(X_R, Y_R) - Z_R                                       (eq. 12)
//
// base_from_flange is the robot pose recorded with the profile (data); flange_from_sensor is
// the hand-eye pose (X_SZ .. RZ_SZ); base_from_plate is the plate pose (X_BR .. RZ_BR).
#ifndef LPCAL_MODEL_TRANSFORM_CHAIN_H_
#define LPCAL_MODEL_TRANSFORM_CHAIN_H_

#include "model/plate.h"
#include "model/pose.h"
#include "model/profilometer.h"

namespace lpcal {

// plate_from_sensor for one robot pose: base_from_plate^-1 * base_from_flange * flange_from_sensor.
template <typename T>
Rigid3<T> PlateFromSensor(const T* flange_from_sensor_pose, const T* base_from_plate_pose,
                          const Rigid3<double>& base_from_flange) {
  const Rigid3<T> plate_from_base = Inverse(RigidFromPose(base_from_plate_pose));
  Rigid3<T> base_from_flange_t;
  for (int i = 0; i < 9; ++i) base_from_flange_t.R[i] = T(base_from_flange.R[i]);
  for (int i = 0; i < 3; ++i) base_from_flange_t.t[i] = T(base_from_flange.t[i]);
  return Compose(Compose(plate_from_base, base_from_flange_t),
                 RigidFromPose(flange_from_sensor_pose));
}

// P_R of one detected pixel.
template <typename T>
void PlatePointFromPixel(const T* intrinsics, const T* flange_from_sensor_pose,
                         const T* base_from_plate_pose, const Rigid3<double>& base_from_flange,
                         const T& u, const T& v, T* point_in_plate) {
  T point_in_sensor[3];
  SensorPointFromPixel(intrinsics, u, v, point_in_sensor);
  Apply(PlateFromSensor(flange_from_sensor_pose, base_from_plate_pose, base_from_flange),
        point_in_sensor, point_in_plate);
}

// P_R of one observation of either kind (model/profilometer.h, SensorPointOf).
template <typename T>
void PlatePointOf(bool sensor_xz, const T* intrinsics, const T* flange_from_sensor_pose,
                  const T* base_from_plate_pose, const Rigid3<double>& base_from_flange, const T& a,
                  const T& b, T* point_in_plate) {
  T point_in_sensor[3];
  if (sensor_xz) {
    SensorPointFromXz(intrinsics, a, b, point_in_sensor);
  } else {
    SensorPointFromPixel(intrinsics, a, b, point_in_sensor);
  }
  Apply(PlateFromSensor(flange_from_sensor_pose, base_from_plate_pose, base_from_flange),
        point_in_sensor, point_in_plate);
}

// e = Ref(X_R, Y_R) - Z_R on the exact, smooth or coarse plate (model/plate.h).
template <typename T>
T PlateDeviation(const PlateGeometry& plate, const GrooveTable& table, const T* point_in_plate,
                 const PlateSurface& surface) {
  return PlateHeight(plate, table, point_in_plate[0], point_in_plate[1], surface) -
         point_in_plate[2];
}

// The same with the plate's GrooveTable computed here (model/plate.h): for a single point;
// a loop over points takes the table once.
template <typename T>
T PlateDeviation(const PlateGeometry& plate, const T* point_in_plate, const PlateSurface& surface) {
  return PlateDeviation(plate, GrooveTable(plate), point_in_plate, surface);
}

}  // namespace lpcal

#endif  // LPCAL_MODEL_TRANSFORM_CHAIN_H_
