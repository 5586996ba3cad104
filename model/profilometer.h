// The profilometer's intrinsic model: a detected pixel (u, v) to a point in the sensor
// frame {S}. MODEL-NOTES.md, steps 1-5 (the paper's eqs. 1-9 as corrected there).
//
// Intrinsic block layout (model/parameters.h): f, cU, cV, alpha, theta, L, k1, k2, p1, p2, dU, dV.
//
//   x = (u - cU) dU / f,  y = (v - cV) dV / f,  r^2 = x^2 + y^2            (normalized)
//   x_ud = x (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2x^2) + 2 p2 x y          (correction)
//   y_ud = y (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2y^2)
//   u_N = -x_ud,  v_N = -y_ud
//   Z_C = L / (v_N + tan a),  X_C = Z_C v_N,  Y_C = -Z_C u_N                (triangulation)
//   P_S = Rz(theta) Ry(alpha) (P_C - (0, 0, L / tan a))                      (camera -> sensor)
//
// The laser plane is X_C + Z_C tan(alpha) = L; {S} has its origin where the optical axis
// meets that plane, Z_S along the projector's central ray, away from the sensor; with
// theta = 0 every point has X_S = 0 exactly.
#ifndef LPCAL_MODEL_PROFILOMETER_H_
#define LPCAL_MODEL_PROFILOMETER_H_

#include <cmath>

#include "model/parameters.h"
#include "model/pose.h"

namespace lpcal {

// Observed normalized coordinates -> corrected (undistorted) normalized coordinates.
template <typename T>
void CorrectDistortion(const T* intrinsics, const T& x, const T& y, T* x_ud, T* y_ud) {
  const T& k1 = intrinsics[kK1];
  const T& k2 = intrinsics[kK2];
  const T& p1 = intrinsics[kP1];
  const T& p2 = intrinsics[kP2];
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + k1 * r2 + k2 * r2 * r2;
  *x_ud = x * radial + p1 * (r2 + T(2.0) * x * x) + T(2.0) * p2 * x * y;
  *y_ud = y * radial + T(2.0) * p1 * x * y + p2 * (r2 + T(2.0) * y * y);
}

// Pixel (u, v) -> point in {S}. u and v are templated too so that the sensitivity to the
// detection can be taken by autodiff (GUM budget); pass T(u), T(v) from data.
template <typename T>
void SensorPointFromPixel(const T* intrinsics, const T& u, const T& v, T* point_in_sensor) {
  using std::cos;
  using std::sin;
  using std::tan;
  const T& f = intrinsics[kF];
  const T x = (u - intrinsics[kCU]) * intrinsics[kDU] / f;
  const T y = (v - intrinsics[kCV]) * intrinsics[kDV] / f;
  T x_ud, y_ud;
  CorrectDistortion(intrinsics, x, y, &x_ud, &y_ud);
  const T u_n = -x_ud;
  const T v_n = -y_ud;

  const T alpha = intrinsics[kAlpha] * kDegToRad;
  const T theta = intrinsics[kTheta] * kDegToRad;
  const T& L = intrinsics[kL];
  const T ta = tan(alpha);
  const T z_c = L / (v_n + ta);
  const T x_c = z_c * v_n;
  const T y_c = -z_c * u_n;
  const T z_rel = z_c - L / ta;  // Z_C relative to the origin of {S}

  // Ry(alpha) then Rz(theta).
  const T ca = cos(alpha), sa = sin(alpha), ct = cos(theta), st = sin(theta);
  const T qx = ca * x_c + sa * z_rel;
  const T qy = y_c;
  const T qz = -sa * x_c + ca * z_rel;
  point_in_sensor[0] = ct * qx - st * qy;
  point_in_sensor[1] = st * qx + ct * qy;
  point_in_sensor[2] = qz;
}

// The camera's pose in {S} (sensor_from_camera): P_S = R_CS (P_C - (0,0,L/tan a)).
// Used by the simulator, which needs the camera centre and the laser plane in {S}.
inline Rigid3<double> SensorFromCamera(const double* intrinsics) {
  const double alpha = intrinsics[kAlpha] * kDegToRad;
  const double theta = intrinsics[kTheta] * kDegToRad;
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  const double ct = std::cos(theta), st = std::sin(theta);
  // Rz(theta) * Ry(alpha)
  const double Ry[9] = {ca, 0, sa, 0, 1, 0, -sa, 0, ca};
  const double Rz[9] = {ct, -st, 0, st, ct, 0, 0, 0, 1};
  Rigid3<double> out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.R[3 * i + j] = Rz[3 * i] * Ry[j] + Rz[3 * i + 1] * Ry[3 + j] + Rz[3 * i + 2] * Ry[6 + j];
    }
  }
  const double z0 = intrinsics[kL] / std::tan(alpha);
  for (int i = 0; i < 3; ++i) out.t[i] = -out.R[3 * i + 2] * z0;
  return out;
}

}  // namespace lpcal

#endif  // LPCAL_MODEL_PROFILOMETER_H_
