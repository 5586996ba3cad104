#include "solver/profile_cost.h"

#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <vector>

#include "model/column_root.h"
#include "model/parameters.h"
#include "model/transform_chain.h"

namespace lpcal {

ProfileCost::ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange,
                         const uint16_t* u, const double* v, int num_points,
                         const PlateSurface& surface, const PointLoss& loss,
                         const double* detection_scale)
    : plate_(plate),
      table_(plate),
      base_from_flange_(base_from_flange),
      u_(u),
      x_(nullptr),
      v_(v),
      n_(num_points),
      surface_(surface),
      loss_(loss),
      scale_(detection_scale) {
  set_num_residuals(num_points);
  mutable_parameter_block_sizes()->assign({kNumIntrinsics, kPoseSize, kPoseSize});
}

ProfileCost::ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange,
                         SensorXz points, int num_points, const PlateSurface& surface,
                         const PointLoss& loss)
    : plate_(plate),
      table_(plate),
      base_from_flange_(base_from_flange),
      u_(nullptr),
      x_(points.x),
      v_(points.z),
      n_(num_points),
      surface_(surface),
      loss_(loss),
      scale_(nullptr) {
  set_num_residuals(num_points);
  mutable_parameter_block_sizes()->assign({kNumIntrinsics, kPoseSize, kPoseSize});
}

ProfileCost* ProfileCost::Of(const Observations& obs, const ProfileObservation& p,
                             const PlateGeometry& plate, const PlateSurface& surface,
                             const PointLoss& loss, const double* detection_scale) {
  const int n = static_cast<int>(p.end - p.begin);
  if (obs.sensor_xz) {
    return new ProfileCost(plate, p.base_from_flange,
                           SensorXz{obs.x.data() + p.begin, obs.v.data() + p.begin}, n, surface,
                           loss);
  }
  return new ProfileCost(plate, p.base_from_flange, obs.u.data() + p.begin, obs.v.data() + p.begin,
                         n, surface, loss, detection_scale);
}

bool ProfileCost::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const bool want_j = jacobians != nullptr && (jacobians[0] || jacobians[1] || jacobians[2]);
  if (!want_j) return EvaluateRows(parameters, residuals, nullptr, nullptr, nullptr);
  if (jacobians[1] == nullptr && jacobians[2] == nullptr) {
    return EvaluateRows(parameters, residuals, jacobians[0], nullptr, nullptr);
  }
  // J over [hand-eye | plate] = G T (the header), row by row.
  thread_local std::vector<double> twist;
  twist.resize(static_cast<size_t>(n_) * kTwistSize);
  Eigen::Matrix<double, kTwistSize, 2 * kPoseSize, Eigen::RowMajor> map;
  if (!EvaluateRows(parameters, residuals, jacobians[0], twist.data(), map.data())) return false;
  for (int i = 0; i < n_; ++i) {
    const Eigen::Map<const Eigen::Matrix<double, 1, kTwistSize>> g(
        twist.data() + static_cast<size_t>(i) * kTwistSize);
    const Eigen::Matrix<double, 1, 2 * kPoseSize> row = g * map;
    for (int b = 1; b <= 2; ++b) {
      if (jacobians[b] == nullptr) continue;
      double* out = jacobians[b] + static_cast<size_t>(i) * kPoseSize;
      for (int c = 0; c < kPoseSize; ++c) out[c] = row[(b - 1) * kPoseSize + c];
    }
  }
  return true;
}

bool ProfileCost::EvaluateTwist(double const* const* parameters, double* residuals,
                                double* j_intrinsics, double* twist_rows, double* twist_map) const {
  CHECK(twist_rows != nullptr && twist_map != nullptr);
  return EvaluateRows(parameters, residuals, j_intrinsics, twist_rows, twist_map);
}

bool ProfileCost::EvaluateRows(double const* const* parameters, double* residuals,
                               double* j_intrinsics, double* twist_rows, double* twist_map) const {
  const double* intrinsics = parameters[0];
  const double* flange_from_sensor = parameters[1];
  const double* base_from_plate = parameters[2];
  const SensorTrig<double> trig = SensorTrigOf(intrinsics);
  const bool reuse = SameRootParameters(parameters);

  if (j_intrinsics == nullptr && twist_rows == nullptr) {
    const Rigid3<double> plate_from_sensor =
        PlateFromSensor(flange_from_sensor, base_from_plate, base_from_flange_);
    RootTrail trail;
    for (int i = 0; i < n_; ++i) {
      const DetectionRow row = Row(intrinsics, trig, plate_from_sensor, i, reuse, &trail);
      double dr_dd;
      if (row.rooted) {  // d_i = s_i (v_i - v^_i): the Newton remainder left out (the header)
        loss_.AtSlope(row.slope).Apply(row.offset, &residuals[i], &dr_dd);
        continue;
      }
      double p[3];
      if (x_) {
        SensorPointFromXz(intrinsics, x_[i], row.v, p);
      } else {
        SensorPointFromPixel(intrinsics, trig, static_cast<double>(u_[i]), row.v, p);
      }
      Apply(plate_from_sensor, p, p);
      loss_.AtSlope(row.slope).Apply(
          row.offset + row.factor * PlateDeviation(plate_, table_, p, surface_), &residuals[i],
          &dr_dd);
    }
    return true;
  }

  Rigid3<double> Tv;
  if (twist_rows != nullptr) {
    // plate_from_sensor with derivatives over the 12 pose numbers (hand-eye 0..5, plate
    // 6..11), and from them the map T: column k = (omega_k, dt/dk), omega_k the axial vector
    // of dR/dk R^T (skew-symmetric; its symmetric part, zero but for rounding, is left out).
    using JP = ceres::Jet<double, 2 * kPoseSize>;
    JP he[kPoseSize], pl[kPoseSize];
    for (int k = 0; k < kPoseSize; ++k) {
      he[k] = JP(flange_from_sensor[k], k);
      pl[k] = JP(base_from_plate[k], kPoseSize + k);
    }
    const Rigid3<JP> T = PlateFromSensor(he, pl, base_from_flange_);
    for (int k = 0; k < 9; ++k) Tv.R[k] = T.R[k].a;
    for (int k = 0; k < 3; ++k) Tv.t[k] = T.t[k].a;
    for (int k = 0; k < 2 * kPoseSize; ++k) {
      double m[9];  // dR/dk R^T
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          m[3 * a + b] = T.R[3 * a].v[k] * Tv.R[3 * b] + T.R[3 * a + 1].v[k] * Tv.R[3 * b + 1] +
                         T.R[3 * a + 2].v[k] * Tv.R[3 * b + 2];
        }
      }
      const int cols = 2 * kPoseSize;
      twist_map[0 * cols + k] = 0.5 * (m[7] - m[5]);
      twist_map[1 * cols + k] = 0.5 * (m[2] - m[6]);
      twist_map[2 * cols + k] = 0.5 * (m[3] - m[1]);
      for (int a = 0; a < 3; ++a) twist_map[(3 + a) * cols + k] = T.t[a].v[k];
    }
  } else {
    Tv = PlateFromSensor(flange_from_sensor, base_from_plate, base_from_flange_);
  }

  // dP_S over the camera's intrinsics f .. dV (image_v: model/profilometer.h, the chain
  // composed at the normalized coordinates); sx, sz enter P_S linearly (sensor_xz), their
  // columns written directly.
  // (Its Jets are built once per evaluation, and only where that Jacobian is wanted.)
  std::optional<SensorPointJacobian> sensor_jacobian;
  if (j_intrinsics != nullptr && x_ == nullptr) sensor_jacobian.emplace(intrinsics);
  double dps[3 * kNumCameraIntrinsics] = {};  // sensor_xz: zero

  using J2 = ceres::Jet<double, 2>;
  RootTrail trail;
  for (int i = 0; i < n_; ++i) {
    const DetectionRow row = Row(intrinsics, trig, Tv, i, reuse, &trail);
    double psv[3];
    if (x_) {  // dP_S/d(f .. dV) = 0 (dps)
      SensorPointFromXz(intrinsics, x_[i], row.v, psv);
    } else if (j_intrinsics == nullptr) {  // only the pose's derivatives: P_S in double
      SensorPointFromPixel(intrinsics, trig, static_cast<double>(u_[i]), row.v, psv);
    } else {
      (*sensor_jacobian)(static_cast<double>(u_[i]), row.v, psv, dps);
    }
    double rp[3];  // R P_S
    for (int k = 0; k < 3; ++k) {
      rp[k] = Tv.R[3 * k] * psv[0] + Tv.R[3 * k + 1] * psv[1] + Tv.R[3 * k + 2] * psv[2];
    }
    const double pr[3] = {rp[0] + Tv.t[0], rp[1] + Tv.t[1], rp[2] + Tv.t[2]};
    const J2 ref = PlateHeight(plate_, table_, J2(pr[0], 0), J2(pr[1], 1), surface_);
    double dr_dd;
    loss_.AtSlope(row.slope).Apply(row.offset + row.factor * (ref.a - pr[2]), &residuals[i],
                                   &dr_dd);
    // de/dP_R, scaled by dd/de (1, or s/e' in the detection form) and the loss' dr/dd.
    const double dr_de = dr_dd * row.factor;
    const double w[3] = {dr_de * ref.v[0], dr_de * ref.v[1], -dr_de};
    if (j_intrinsics != nullptr) {
      double wr[3];  // w^T R
      for (int j = 0; j < 3; ++j) wr[j] = w[0] * Tv.R[j] + w[1] * Tv.R[3 + j] + w[2] * Tv.R[6 + j];
      double* out = j_intrinsics + static_cast<size_t>(i) * kNumIntrinsics;
      for (int c = 0; c < kNumCameraIntrinsics; ++c) {
        out[c] = wr[0] * dps[c] + wr[1] * dps[kNumCameraIntrinsics + c] +
                 wr[2] * dps[2 * kNumCameraIntrinsics + c];
      }
      // dP_S/dsx = (0, x, 0), dP_S/dsz = (0, 0, z) (sensor_xz); 0 for image_v.
      out[kSX] = x_ ? wr[1] * x_[i] : 0.0;
      out[kSZ] = x_ ? wr[2] * v_[i] : 0.0;
    }
    if (twist_rows != nullptr) {  // G_i = (R P_S x w, w)
      double* g = twist_rows + static_cast<size_t>(i) * kTwistSize;
      g[0] = rp[1] * w[2] - rp[2] * w[1];
      g[1] = rp[2] * w[0] - rp[0] * w[2];
      g[2] = rp[0] * w[1] - rp[1] * w[0];
      g[3] = w[0];
      g[4] = w[1];
      g[5] = w[2];
    }
  }
  return true;
}

bool ProfileCost::SameRootParameters(double const* const* parameters) const {
  if (scale_ == nullptr || x_ != nullptr) return false;
  constexpr int kSizes[3] = {kNumIntrinsics, kPoseSize, kPoseSize};
  bool same = roots_kept_;
  for (int b = 0, k = 0; b < 3; ++b) {
    for (int c = 0; c < kSizes[b]; ++c, ++k) {
      same = same && root_parameters_[k] == parameters[b][c];
      root_parameters_[k] = parameters[b][c];
    }
  }
  if (!roots_kept_) {
    root_v_.assign(n_, std::nan(""));
    root_slope_.assign(n_, std::nan(""));
    roots_kept_ = true;
  }
  return same;
}

ProfileCost::DetectionRow ProfileCost::Row(const double* intrinsics, const SensorTrig<double>& trig,
                                           const Rigid3<double>& plate_from_sensor, int i,
                                           bool reuse, RootTrail* trail) const {
  DetectionRow row;
  row.v = v_[i];
  if (scale_ == nullptr || x_ != nullptr || !std::isfinite(scale_[i])) return row;
  ColumnRoot root;
  if (reuse) {
    root.found = std::isfinite(root_v_[i]);
    root.v = root_v_[i];
    root.slope = root_slope_[i];
  } else {
    root = RootFromKept(intrinsics, trig, plate_from_sensor, i, trail);
    root_v_[i] = root.found ? root.v : std::nan("");
    root_slope_[i] = root.slope;
  }
  if (!root.found) return row;
  row.rooted = true;
  row.v = root.v;
  row.slope = scale_[i];
  row.factor = scale_[i] / root.slope;
  row.offset = scale_[i] * (v_[i] - root.v);
  return row;
}

ColumnRoot ProfileCost::RootFromKept(const double* intrinsics, const SensorTrig<double>& trig,
                                     const Rigid3<double>& plate_from_sensor, int i,
                                     RootTrail* trail) const {
  const double u = u_[i];
  const double kept = roots_kept_ ? root_v_[i] : std::nan("");
  // Newton's starts in turn (the header): the trail's, the kept root, the detection; a start
  // that is none (NaN) or one tried already is skipped.
  const double starts[3] = {trail->Start(u, kept), kept, v_[i]};
  ColumnRoot root;
  for (int k = 0; k < 3 && !root.found; ++k) {
    const double start = starts[k];
    if (!std::isfinite(start) || (k > 0 && start == starts[0]) || (k > 1 && start == starts[1])) {
      continue;
    }
    root = FindColumnRoot(plate_, table_, surface_, intrinsics, trig, plate_from_sensor, u, v_[i],
                          start);
  }
  if (root.found) trail->Push(u, root.v, root.v - kept);
  return root;
}

void ProfileCost::KeepRoots(double const* const* parameters, const double* roots) const {
  if (scale_ == nullptr || x_ != nullptr) return;
  SameRootParameters(parameters);
  for (int i = 0; i < n_; ++i) {
    root_v_[i] = roots[i];
    root_slope_[i] = std::isfinite(roots[i]) ? scale_[i] : std::nan("");
  }
}

void ProfileCost::RootsKept(double* roots) const {
  for (int i = 0; i < n_; ++i) roots[i] = roots_kept_ ? root_v_[i] : std::nan("");
}

void ProfileCost::WarmStart(const float* roots) const {
  if (scale_ == nullptr || x_ != nullptr) return;
  // NaN parameters: never the same as an evaluation's (SameRootParameters), so only a start.
  std::fill(std::begin(root_parameters_), std::end(root_parameters_), std::nan(""));
  root_v_.assign(roots, roots + n_);
  root_slope_.assign(n_, std::nan(""));
  roots_kept_ = true;
}

void ProfileCost::DetectionScales(double const* const* parameters, double* scales,
                                  double* roots) const {
  const Rigid3<double> plate_from_sensor =
      PlateFromSensor(parameters[1], parameters[2], base_from_flange_);
  const SensorTrig<double> trig = SensorTrigOf(parameters[0]);
  // A detection-form cost keeps these roots (SameRootParameters records the parameters).
  const bool keep = scale_ != nullptr && x_ == nullptr;
  if (keep) SameRootParameters(parameters);
  RootTrail trail;
  for (int i = 0; i < n_; ++i) {
    if (x_) {  // sensor_xz: de/dz = sz w^T R (0, 0, 1), w = (dRef/dX, dRef/dY, -1)
      double p[3];
      SensorPointFromXz(parameters[0], x_[i], v_[i], p);
      Apply(plate_from_sensor, p, p);
      using J2 = ceres::Jet<double, 2>;
      const J2 ref = PlateHeight(plate_, table_, J2(p[0], 0), J2(p[1], 1), surface_);
      const double* R = plate_from_sensor.R;
      scales[i] = parameters[0][kSZ] * (ref.v[0] * R[2] + ref.v[1] * R[5] - R[8]);
      continue;
    }
    // Newton's start (the header): the columns before, the root kept (WarmStart), the detection.
    const ColumnRoot root = RootFromKept(parameters[0], trig, plate_from_sensor, i, &trail);
    scales[i] = root.found ? root.slope : std::nan("");
    if (roots) roots[i] = root.found ? root.v : std::nan("");
    if (keep) {  // the roots at these parameters, for an evaluation at them (the header)
      root_v_[i] = root.found ? root.v : std::nan("");
      root_slope_[i] = root.slope;
    }
  }
}

}  // namespace lpcal
