#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "model/column_root.h"
#include "model/parameters.h"
#include "model/pose.h"
#include "model/profilometer.h"
#include "model/transform_chain.h"

namespace lpcal {
namespace {

TEST(PoseTest, HandComputedRotation) {
  // Rz(90) Ry(0) Rx(0): x -> y.
  const double pose[6] = {1, 2, 3, 0, 0, 90};
  const Rigid3<double> T = RigidFromPose(pose);
  const double p[3] = {1, 0, 0};
  double q[3];
  Apply(T, p, q);
  EXPECT_NEAR(q[0], 1.0, 1e-15);
  EXPECT_NEAR(q[1], 3.0, 1e-15);
  EXPECT_NEAR(q[2], 3.0, 1e-15);
  // Fixed axes: Rz(90) * Rx(90) maps y -> z (by Rx) then z stays z.
  const double pose2[6] = {0, 0, 0, 90, 0, 90};
  const Rigid3<double> T2 = RigidFromPose(pose2);
  const double y[3] = {0, 1, 0};
  Apply(T2, y, q);
  EXPECT_NEAR(q[0], 0.0, 1e-15);
  EXPECT_NEAR(q[1], 0.0, 1e-15);
  EXPECT_NEAR(q[2], 1.0, 1e-15);
  // x by Rx stays x, then Rz(90) makes it y.
  const double x[3] = {1, 0, 0};
  Apply(T2, x, q);
  EXPECT_NEAR(q[1], 1.0, 1e-15);
}

TEST(PoseTest, PoseRoundTripAndInverse) {
  const double pose[6] = {112.64, 5.81, 220.5, 4.169, -14.879, -135.043};
  const Rigid3<double> T = RigidFromPose(pose);
  double back[6];
  PoseFromRigid(T, back);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], pose[i], 1e-12);
  const Rigid3<double> I = Compose(T, Inverse(T));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(I.R[i], (i % 4 == 0) ? 1.0 : 0.0, 1e-15);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(I.t[i], 0.0, 1e-12);
}

// Hand-computed nominal values of the intrinsic chain at the paper's fitted values.
TEST(ProfilometerTest, PrincipalPointMapsToSensorOrigin) {
  ParamVector p = DefaultParamValues();
  p[kF] = 8.387;
  p[kAlpha] = 12.079;
  p[kL] = 29.878;
  p[kCU] = 329.0;
  p[kCV] = 247.0;
  double ps[3];
  SensorPointFromPixel<double>(p.data(), 329.0, 247.0, ps);
  // u = cU, v = cV: x = y = 0, Z_C = L / tan(alpha) = 139.6 mm: the origin of {S}.
  EXPECT_NEAR(ps[0], 0.0, 1e-12);
  EXPECT_NEAR(ps[1], 0.0, 1e-12);
  EXPECT_NEAR(ps[2], 0.0, 1e-12);
  EXPECT_NEAR(p[kL] / std::tan(p[kAlpha] * kDegToRad), 139.6, 0.05);
}

// A sensor whose chain is easy by hand: alpha 45 deg (tan = 1), L 100, dU / f = dV / f =
// 0.001, no distortion, theta 0.
ParamVector HandComputedSensor() {
  ParamVector p = DefaultParamValues();
  p[kF] = 8.0;
  p[kCU] = 329.0;
  p[kCV] = 247.0;
  p[kAlpha] = 45.0;
  p[kL] = 100.0;
  p[kTheta] = 0.0;
  p[kK1] = p[kK2] = p[kP1] = p[kP2] = 0.0;
  p[kDU] = p[kDV] = 0.008;
  return p;
}

TEST(ProfilometerTest, HandComputedPoint) {
  ParamVector p = HandComputedSensor();
  // u = 429, v = 147: x = 0.1, y = -0.1; u_N = -0.1, v_N = 0.1.
  // Z_C = 100 / 1.1 = 90.909..., X_C = 9.0909..., Y_C = 9.0909...
  // P' = (X_C, Y_C, Z_C - 100); Ry(45): X_S = (X_C + Z_C - 100)/sqrt2 = 0,
  // Z_S = (-X_C + Z_C - 100)/sqrt2 = -18.1818.../sqrt2.
  double ps[3];
  SensorPointFromPixel<double>(p.data(), 429.0, 147.0, ps);
  const double zc = 100.0 / 1.1;
  EXPECT_NEAR(ps[0], 0.0, 1e-12);
  EXPECT_NEAR(ps[1], 0.1 * zc, 1e-12);
  EXPECT_NEAR(ps[2], (-0.1 * zc + zc - 100.0) / std::sqrt(2.0), 1e-12);
  // theta = 90 deg turns X_S into Y_S: (X, Y) -> (-Y, X).
  p[kTheta] = 90.0;
  double pt[3];
  SensorPointFromPixel<double>(p.data(), 429.0, 147.0, pt);
  EXPECT_NEAR(pt[0], -ps[1], 1e-12);
  EXPECT_NEAR(pt[1], ps[0], 1e-12);
  EXPECT_NEAR(pt[2], ps[2], 1e-12);
}

TEST(ProfilometerTest, DistortionHandComputed) {
  ParamVector p = DefaultParamValues();
  p[kK1] = 0.1;
  p[kK2] = -1.0;
  p[kP1] = 0.01;
  p[kP2] = -0.02;
  const double x = 0.2, y = -0.1, r2 = 0.05;
  double xu, yu;
  CorrectDistortion<double>(p.data(), x, y, &xu, &yu);
  const double radial = 1.0 + 0.1 * r2 - 1.0 * r2 * r2;  // 1.0025
  EXPECT_NEAR(xu, x * radial + 0.01 * (r2 + 2 * x * x) + 2 * -0.02 * x * y, 1e-15);
  EXPECT_NEAR(yu, y * radial + 2 * 0.01 * x * y + -0.02 * (r2 + 2 * y * y), 1e-15);
  EXPECT_NEAR(xu, 0.2005 + 0.0013 + 0.0008, 1e-15);
}

// SensorPointJacobian (the chain composed at the normalized coordinates) against the
// Jet<12> of SensorPointFromPixel itself: every intrinsic nonzero where it can be (theta,
// k2, both tangential terms, dU != dV), pixels across the image. The values are the same
// functions; the derivatives agree to rounding: measured on a 91 x 54 pixel grid, at most
// 9.2e-13 of the row's largest derivative (dV's column, the two orders of the products
// differing in their last bits through the triangulation's cancellation); 1e-10 asserted,
// while an error of the chain rule (a term left out, a sign) is O(1) of it.
TEST(ProfilometerTest, SensorPointJacobianMatchesAutodiff) {
  ParamVector p = DefaultParamValues();
  p[kTheta] = 1.5;
  p[kK1] = 0.07;
  p[kK2] = -0.4;
  p[kP1] = 0.004;
  p[kP2] = -0.006;
  p[kDV] = 0.0061;
  p[kCU] = 331.2;
  using J = ceres::Jet<double, kNumCameraIntrinsics>;
  J intr[kNumIntrinsics];
  for (int k = 0; k < kNumIntrinsics; ++k) {
    intr[k] = k < kNumCameraIntrinsics ? J(p[k], k) : J(p[k]);
  }
  const SensorPointJacobian jacobian(p.data());
  for (double u : {0.0, 100.5, 329.0, 658.0}) {
    for (double v : {3.0, 200.25, 490.0}) {
      J ref[3];
      SensorPointFromPixel(intr, SensorTrigOf(intr), J(u), J(v), ref);
      double point[3], d[3 * kNumCameraIntrinsics];
      jacobian(u, v, point, d);
      for (int r = 0; r < 3; ++r) {
        // The point: the same operations in double as in the Jets' values (rounding only).
        EXPECT_NEAR(point[r], ref[r].a, 1e-12 * (1.0 + std::abs(ref[r].a))) << u << " " << v;
        for (int c = 0; c < kNumCameraIntrinsics; ++c) {
          EXPECT_NEAR(d[r * kNumCameraIntrinsics + c], ref[r].v[c],
                      1e-10 * (1.0 + ref[r].v.cwiseAbs().maxCoeff()))
              << ParamName(c) << " row " << r << " at " << u << " " << v;
        }
      }
    }
  }
}

// A hand-computed column: at the principal point (x = y = 0, theta = 0) a change of cU moves
// x by -dU/f, u_N = -x by +dU/f, and Y_S = Y_C = -Z_C u_N with Z_C = L / tan(alpha) there, so
// dY_S/dcU = -(L / tan alpha) (dU / f); nothing else moves Y_S at first order but f and dU
// (x = 0 makes those zero too) and the distortion's terms vanish with r = 0. The value is
// ~0.1 mm/px from a handful of operations, so 1e-14 is 1e-13 relative: rounding with room.
TEST(ProfilometerTest, SensorPointJacobianHandComputed) {
  const ParamVector p = DefaultParamValues();
  const SensorPointJacobian jacobian(p.data());
  double point[3], d[3 * kNumCameraIntrinsics];
  jacobian(p[kCU], p[kCV], point, d);
  const double expected = -(p[kL] / std::tan(p[kAlpha] * kDegToRad)) * (p[kDU] / p[kF]);
  EXPECT_NEAR(d[1 * kNumCameraIntrinsics + kCU], expected, 1e-14);
  for (int c : {kF, kDU, kK1, kK2, kP1, kP2}) {
    EXPECT_NEAR(d[1 * kNumCameraIntrinsics + c], 0.0, 1e-14) << ParamName(c);
  }
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(point[r], 0.0, 1e-12);
}

// docs/model.md: with theta = 0 every point has X_S = 0 exactly, for any pixel and distortion.
TEST(ProfilometerTest, ThetaZeroGivesPlanarProfile) {
  ParamVector p = DefaultParamValues();
  p[kK1] = 0.07;
  p[kP2] = -0.01;
  for (double u : {0.0, 100.5, 329.0, 658.0}) {
    for (double v : {0.0, 200.25, 493.0}) {
      double ps[3];
      SensorPointFromPixel<double>(p.data(), u, v, ps);
      EXPECT_NEAR(ps[0], 0.0, 1e-12) << u << " " << v;
    }
  }
}

TEST(ProfilometerTest, SensorFromCameraMatchesChain) {
  // The camera centre, pushed through the chain's camera -> sensor map, and the ray of a
  // pixel must meet the point that the chain returns.
  const ParamVector p = DefaultParamValues();
  const Rigid3<double> s_from_c = SensorFromCamera(p.data());
  double ps[3];
  SensorPointFromPixel<double>(p.data(), 100.0, 300.0, ps);
  // Point back into {C}: it must satisfy the laser plane X_C + Z_C tan(a) = L.
  const Rigid3<double> c_from_s = Inverse(s_from_c);
  double pc[3];
  Apply(c_from_s, ps, pc);
  EXPECT_NEAR(pc[0] + pc[2] * std::tan(p[kAlpha] * kDegToRad), p[kL], 1e-10);
  // and project to the pixel's corrected normalized coordinates: x_ud = Y_C/Z_C.
  const double x = (100.0 - p[kCU]) * p[kDU] / p[kF];
  EXPECT_NEAR(pc[1] / pc[2], x, 1e-12);
}

// The frame chain with poses simple enough to compute by hand:
//   P_S at u = cU, v = cV is {S}'s origin (0, 0, 0);
//   flange_from_sensor: t = (10, 20, 30), Rz(90)      -> P_Z = (10, 20, 30)
//   base_from_flange:   t = (100, 0, 0),  Rx(180)     -> P_B = (110, -20, -30)
//   base_from_plate:    t = (100, -20, -40), Rz(90)   -> P_R = Rz(-90) (10, 0, 10) = (0, -10, 10)
// and a second pixel whose P_S is known from HandComputedPoint's numbers.
TEST(TransformChainTest, HandComputedChain) {
  ParamVector p = DefaultParamValues();
  p[kCU] = 329.0;
  p[kCV] = 247.0;
  const double he[6] = {10, 20, 30, 0, 0, 90};
  const double plate[6] = {100, -20, -40, 0, 0, 90};
  const double robot[6] = {100, 0, 0, 180, 0, 0};
  const Rigid3<double> base_from_flange = RigidFromPose(robot);
  double pr[3];
  PlatePointFromPixel<double>(p.data(), he, plate, base_from_flange, 329.0, 247.0, pr);
  EXPECT_NEAR(pr[0], 0.0, 1e-12);
  EXPECT_NEAR(pr[1], -10.0, 1e-12);
  EXPECT_NEAR(pr[2], 10.0, 1e-12);
  // Deviation from the exact plate: (0, -10) is in the central x-groove (x = 0): Ref = -6.5,
  // e = -6.5 - 10.
  const PlateGeometry g;
  EXPECT_NEAR(PlateDeviation(g, pr, 0.0), -16.5, 1e-12);
}

// The model's row for a column, on the flat top, by hand. HandComputedSensor (alpha 45 deg,
// L 100, dV/f 0.001): v_N = -(v - cV) dV/f and, with tan = 1,
//   Z_S(v_N) = L cos(a) (1 - v_N) / (1 + v_N) - L cos(a) / tan(a) = (100/sqrt2) (-2 v_N / (1 +
//   v_N)).
// The plate {R} translated by (12.5, 3.5, t_z) from {S} with t_z = -Z_S(0.1) = 18.1818/sqrt2:
// column 429's ray meets the top (Z_R = 0) at v_N = 0.1, i.e. v = 147, at (X_R, Y_R) =
// (12.5, 9.0909 + 3.5), clear of every groove. e = -Z_R, so e' = -dZ_S/dv =
// -(100/sqrt2) 2 / (1 + v_N)^2 * 0.001 = -0.2 / (sqrt2 * 1.21) mm/px.
TEST(ColumnRootTest, HandComputedFlatTop) {
  const ParamVector p = HandComputedSensor();
  Rigid3<double> plate_from_sensor = RigidFromPose(std::array<double, 6>{}.data());
  plate_from_sensor.t[0] = 12.5;
  plate_from_sensor.t[1] = 3.5;
  plate_from_sensor.t[2] = (100.0 / 1.1) * 0.2 / std::sqrt(2.0);  // -Z_S(0.1) = 18.18/sqrt2
  const PlateGeometry g;
  const PlateSurface smooth(0.005);
  for (double v0 : {147.0, 150.0, 140.0, 160.0}) {
    const ColumnRoot root = FindColumnRoot(g, smooth, p.data(), plate_from_sensor, 429.0, v0);
    ASSERT_TRUE(root.found) << v0;
    // Newton's last step is < 1e-4 px and its error ~ (e''/2e') step^2 with e''/e' ~ 2e-3
    // per px here: ~1e-11 px, far below 1e-9.
    EXPECT_NEAR(root.v, 147.0, 1e-9) << v0;
    // e' at the last iterate, within 1e-4 px of the root: relative ~2e-7, i.e. ~2e-8 mm/px
    // (measured 5e-9 at most, from 13 px off).
    EXPECT_NEAR(root.slope, -0.2 / (std::sqrt(2.0) * 1.21), 1e-7) << v0;
    // Quadratic convergence: 1 step from the root itself, 3 from 3-13 px off (measured);
    // 4 leaves one step of margin, a linear convergence (a wrong slope) would need ~10.
    EXPECT_LE(root.steps, 4) << v0;
  }
  // Beyond the reach (40 px from the detection) there is no root to report.
  EXPECT_FALSE(FindColumnRoot(g, smooth, p.data(), plate_from_sensor, 429.0, 207.0).found);
}

TEST(ParametersTest, NamesAndNearest) {
  EXPECT_EQ(FindParam("RZ_SZ").value(), kRZSZ);
  EXPECT_FALSE(FindParam("rz_sz").has_value());
  EXPECT_EQ(NearestParamName("rz_sz"), "RZ_SZ");
  EXPECT_EQ(NearestParamName("alfa"), "alpha");
  EXPECT_EQ(std::string(ParamName(kXBR)), "X_BR");
}

}  // namespace
}  // namespace lpcal
