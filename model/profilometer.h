// The profilometer's intrinsic model: a detected pixel (u, v) to a point in the sensor
// frame {S}. docs/model.md, steps 1-5 (the paper's eqs. 1-9 as corrected there).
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

#include <ceres/jet.h>

#include <cmath>

#include "model/parameters.h"
#include "model/pose.h"

namespace lpcal {

// Observed normalized coordinates -> corrected (undistorted) normalized coordinates.
// P is the intrinsics' scalar, T the coordinates' (P, or a Jet over the pixel when P is double).
template <typename P, typename T>
void CorrectDistortion(const P* intrinsics, const T& x, const T& y, T* x_ud, T* y_ud) {
  const P& k1 = intrinsics[kK1];
  const P& k2 = intrinsics[kK2];
  const P& p1 = intrinsics[kP1];
  const P& p2 = intrinsics[kP2];
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + k1 * r2 + k2 * r2 * r2;
  *x_ud = x * radial + p1 * (r2 + T(2.0) * x * x) + T(2.0) * p2 * x * y;
  *y_ud = y * radial + T(2.0) * p1 * x * y + p2 * (r2 + T(2.0) * y * y);
}

// The trigonometry of alpha and theta, shared by every pixel of one sensor (computed once
// per evaluation instead of once per point).
template <typename P>
struct SensorTrig {
  P tan_a, cos_a, sin_a, cos_t, sin_t;
  P z0;  // L / tan(alpha): {S}'s origin on the optical axis
};

template <typename P>
SensorTrig<P> SensorTrigOf(const P* intrinsics) {
  using std::cos;
  using std::sin;
  using std::tan;
  const P alpha = intrinsics[kAlpha] * kDegToRad;
  const P theta = intrinsics[kTheta] * kDegToRad;
  SensorTrig<P> s;
  s.tan_a = tan(alpha);
  s.cos_a = cos(alpha);
  s.sin_a = sin(alpha);
  s.cos_t = cos(theta);
  s.sin_t = sin(theta);
  s.z0 = intrinsics[kL] / s.tan_a;
  return s;
}

// Steps 4-5 alone: the corrected normalized coordinates (u_N, v_N) -> point in {S}
// (triangulation on the laser plane, camera -> sensor). P the intrinsics' scalar (L and the
// trigonometry), T the coordinates' and the point's.
template <typename P, typename T>
void SensorPointFromNormalized(const P* intrinsics, const SensorTrig<P>& trig, const T& u_n,
                               const T& v_n, T* point_in_sensor) {
  const P& L = intrinsics[kL];
  const T z_c = L / (v_n + trig.tan_a);
  const T x_c = z_c * v_n;
  const T y_c = -z_c * u_n;
  const T z_rel = z_c - trig.z0;  // Z_C relative to the origin of {S}

  // Ry(alpha) then Rz(theta).
  const T qx = trig.cos_a * x_c + trig.sin_a * z_rel;
  const T qy = y_c;
  const T qz = -trig.sin_a * x_c + trig.cos_a * z_rel;
  point_in_sensor[0] = trig.cos_t * qx - trig.sin_t * qy;
  point_in_sensor[1] = trig.sin_t * qx + trig.cos_t * qy;
  point_in_sensor[2] = qz;
}

// Pixel (u, v) -> point in {S}, with the sensor's trigonometry given. P is the intrinsics'
// scalar, T the pixel's and the point's: P itself, or a Jet over (u, v) with P = double (the
// model's row, model/column_root.h; the sensitivity to the detection, GUM budget).
template <typename P, typename T>
void SensorPointFromPixel(const P* intrinsics, const SensorTrig<P>& trig, const T& u, const T& v,
                          T* point_in_sensor) {
  const P& f = intrinsics[kF];
  const T x = (u - intrinsics[kCU]) * intrinsics[kDU] / f;
  const T y = (v - intrinsics[kCV]) * intrinsics[kDV] / f;
  T x_ud, y_ud;
  CorrectDistortion(intrinsics, x, y, &x_ud, &y_ud);
  SensorPointFromNormalized(intrinsics, trig, T(-x_ud), T(-y_ud), point_in_sensor);
}

// P_S(u, v) and its Jacobian over the camera intrinsics f .. dV at one pixel, the chain
// composed at the normalized coordinates so that every Jet stays narrow (instead of one
// Jet<12> through every step: 17 % of a full-density calibration's CPU samples, the largest
// share; the Jacobian pass ~180 -> 141 ns a point, docs/benchmarks.md):
//   (x, y) = ((u - cU) dU / f, (v - cV) dV / f)           by hand: dx/dcU = -dU/f,
//                                                         dx/ddU = (u - cU)/f, dx/df = -x/f
//   (x_ud, y_ud) = CorrectDistortion(x, y; k1, k2, p1, p2) Jet<6> over (x, y, k1, k2, p1, p2)
//   P_S = SensorPointFromNormalized(-x_ud, -y_ud; L, alpha, theta)
//                                                         Jet<5> over (u_N, v_N, L, alpha, theta)
//   dP/dq = sum_(a = u_N, v_N) dP/da da/dq  (q: f, cU, cV, dU, dV through x, y; k1 .. p2)
// plus P's own columns of L, alpha and theta. The same equations as SensorPointFromPixel (its
// pieces), so the same values to rounding (model_test: the Jacobian against the Jet<12> of
// SensorPointFromPixel, measured within 9.2e-13 of the row's largest derivative). The
// intrinsics' Jets are built once (per evaluation), the points' in the call.
class SensorPointJacobian {
 public:
  using J6 = ceres::Jet<double, 6>;
  using J5 = ceres::Jet<double, 5>;
  explicit SensorPointJacobian(const double* intrinsics) : intrinsics_(intrinsics) {
    for (int k = 0; k < kNumIntrinsics; ++k) {
      distortion_[k] = J6(intrinsics[k]);
      triangulation_[k] = J5(intrinsics[k]);
    }
    const int distortion[4] = {kK1, kK2, kP1, kP2};
    for (int k = 0; k < 4; ++k) distortion_[distortion[k]].v[2 + k] = 1.0;
    triangulation_[kL].v[2] = 1.0;
    triangulation_[kAlpha].v[3] = 1.0;
    triangulation_[kTheta].v[4] = 1.0;
    trig_ = SensorTrigOf(triangulation_);
  }

  // point: P_S (3); jacobian: dP_S/d(f .. dV), 3 x kNumCameraIntrinsics, row-major.
  void operator()(double u, double v, double* point, double* jacobian) const {
    const double* in = intrinsics_;
    const double f = in[kF];
    const double x = (u - in[kCU]) * in[kDU] / f;
    const double y = (v - in[kCV]) * in[kDV] / f;
    J6 x_ud, y_ud;
    CorrectDistortion(distortion_, J6(x, 0), J6(y, 1), &x_ud, &y_ud);
    J5 p[3];
    SensorPointFromNormalized(triangulation_, trig_, J5(-x_ud.a, 0), J5(-y_ud.a, 1), p);
    // d(u_N, v_N) / d(f, cU, cV, dU, dV) through (x, y), and / d(k1, k2, p1, p2).
    const double dx[3] = {-x / f, -in[kDU] / f, (u - in[kCU]) / f};  // f, cU, dU
    const double dy[3] = {-y / f, -in[kDV] / f, (v - in[kCV]) / f};  // f, cV, dV
    for (int r = 0; r < 3; ++r) {
      const double dpu = -p[r].v[0], dpv = -p[r].v[1];  // dP/dx_ud, dP/dy_ud
      // dP/dx and dP/dy through the distortion.
      const double dpx = dpu * x_ud.v[0] + dpv * y_ud.v[0];
      const double dpy = dpu * x_ud.v[1] + dpv * y_ud.v[1];
      double* out = jacobian + r * kNumCameraIntrinsics;
      point[r] = p[r].a;
      out[kF] = dpx * dx[0] + dpy * dy[0];
      out[kCU] = dpx * dx[1];
      out[kCV] = dpy * dy[1];
      out[kDU] = dpx * dx[2];
      out[kDV] = dpy * dy[2];
      out[kK1] = dpu * x_ud.v[2] + dpv * y_ud.v[2];
      out[kK2] = dpu * x_ud.v[3] + dpv * y_ud.v[3];
      out[kP1] = dpu * x_ud.v[4] + dpv * y_ud.v[4];
      out[kP2] = dpu * x_ud.v[5] + dpv * y_ud.v[5];
      out[kL] = p[r].v[2];
      out[kAlpha] = p[r].v[3];
      out[kTheta] = p[r].v[4];
    }
  }

 private:
  const double* intrinsics_;
  J6 distortion_[kNumIntrinsics];
  J5 triangulation_[kNumIntrinsics];
  SensorTrig<J5> trig_;
};

// Pixel (u, v) -> point in {S}. u and v are templated too so that the sensitivity to the
// detection can be taken by autodiff (GUM budget); pass T(u), T(v) from data.
template <typename T>
void SensorPointFromPixel(const T* intrinsics, const T& u, const T& v, T* point_in_sensor) {
  SensorPointFromPixel(intrinsics, SensorTrigOf(intrinsics), u, v, point_in_sensor);
}

// A factory-calibrated profilometer's (x, z) pair (sensor_xz scans, docs/formats.md) ->
// point in {S}: P_S = (0, sx x, sz z), x along the laser line, z along the range axis, sx and
// sz the scale corrections (model/parameters.h). {S} is then the sensor's own measuring frame.
template <typename P, typename T>
void SensorPointFromXz(const P* intrinsics, const T& x, const T& z, T* point_in_sensor) {
  point_in_sensor[0] = T(0.0) * x;
  point_in_sensor[1] = intrinsics[kSX] * x;
  point_in_sensor[2] = intrinsics[kSZ] * z;
}

// The point of one observation (a, b) of either kind: image_v, the pixel (u, v) = (a, b)
// through the camera model; sensor_xz, the pair (x, z) = (a, b). `sensor_xz` is the scans'
// kind (data), never a Jet's value.
template <typename P, typename T>
void SensorPointOf(bool sensor_xz, const P* intrinsics, const SensorTrig<P>& trig, const T& a,
                   const T& b, T* point_in_sensor) {
  if (sensor_xz) {
    SensorPointFromXz(intrinsics, a, b, point_in_sensor);
  } else {
    SensorPointFromPixel(intrinsics, trig, a, b, point_in_sensor);
  }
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
