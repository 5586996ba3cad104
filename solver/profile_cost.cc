#include "solver/profile_cost.h"

#include <ceres/jet.h>

#include <cmath>

#include "model/column_root.h"
#include "model/parameters.h"
#include "model/transform_chain.h"

namespace lpcal {

ProfileCost::ProfileCost(const PlateGeometry& plate, const Rigid3<double>& base_from_flange,
                         const uint16_t* u, const double* v, int num_points,
                         const PlateSurface& surface, const PointLoss& loss,
                         const double* detection_scale)
    : plate_(plate),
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
  const double* intrinsics = parameters[0];
  const double* flange_from_sensor = parameters[1];
  const double* base_from_plate = parameters[2];
  const bool want_j = jacobians != nullptr && (jacobians[0] || jacobians[1] || jacobians[2]);
  const SensorTrig<double> trig = SensorTrigOf(intrinsics);
  const bool reuse = SameRootParameters(parameters);

  if (!want_j) {
    const Rigid3<double> plate_from_sensor =
        PlateFromSensor(flange_from_sensor, base_from_plate, base_from_flange_);
    for (int i = 0; i < n_; ++i) {
      const DetectionRow row = Row(intrinsics, trig, plate_from_sensor, i, reuse);
      double p[3];
      if (x_) {
        SensorPointFromXz(intrinsics, x_[i], row.v, p);
      } else {
        SensorPointFromPixel(intrinsics, trig, static_cast<double>(u_[i]), row.v, p);
      }
      Apply(plate_from_sensor, p, p);
      double dr_dd;
      loss_.AtSlope(row.slope).Apply(row.offset + row.factor * PlateDeviation(plate_, p, surface_),
                                     &residuals[i], &dr_dd);
    }
    return true;
  }

  // plate_from_sensor with derivatives over the 12 pose numbers (hand-eye 0..5, plate 6..11).
  using JP = ceres::Jet<double, 2 * kPoseSize>;
  JP he[kPoseSize], pl[kPoseSize];
  for (int k = 0; k < kPoseSize; ++k) {
    he[k] = JP(flange_from_sensor[k], k);
    pl[k] = JP(base_from_plate[k], kPoseSize + k);
  }
  const Rigid3<JP> T = PlateFromSensor(he, pl, base_from_flange_);
  Rigid3<double> Tv;
  for (int k = 0; k < 9; ++k) Tv.R[k] = T.R[k].a;
  for (int k = 0; k < 3; ++k) Tv.t[k] = T.t[k].a;

  // The camera's intrinsics f .. dV carry the Jet (image_v); sx, sz enter P_S linearly
  // (sensor_xz), their columns written directly.
  using JI = ceres::Jet<double, kNumCameraIntrinsics>;
  JI intr[kNumIntrinsics];
  for (int k = 0; k < kNumIntrinsics; ++k) {
    intr[k] = k < kNumCameraIntrinsics ? JI(intrinsics[k], k) : JI(intrinsics[k]);
  }
  const SensorTrig<JI> trig_j = SensorTrigOf(intr);

  using J2 = ceres::Jet<double, 2>;
  for (int i = 0; i < n_; ++i) {
    const DetectionRow row = Row(intrinsics, trig, Tv, i, reuse);
    JI ps[3];
    if (x_) {
      SensorPointFromXz(intrinsics, JI(x_[i]), JI(row.v), ps);
    } else {
      SensorPointFromPixel(intr, trig_j, JI(u_[i]), JI(row.v), ps);
    }
    const double psv[3] = {ps[0].a, ps[1].a, ps[2].a};
    double pr[3];
    Apply(Tv, psv, pr);
    const J2 ref = PlateHeight(plate_, J2(pr[0], 0), J2(pr[1], 1), surface_);
    double dr_dd;
    loss_.AtSlope(row.slope).Apply(row.offset + row.factor * (ref.a - pr[2]), &residuals[i],
                                   &dr_dd);
    // de/dP_R, scaled by dd/de (1, or s/e' in the detection form) and the loss' dr/dd.
    const double dr_de = dr_dd * row.factor;
    const double w[3] = {dr_de * ref.v[0], dr_de * ref.v[1], -dr_de};
    if (jacobians[0]) {
      double wr[3];  // w^T R
      for (int j = 0; j < 3; ++j) wr[j] = w[0] * Tv.R[j] + w[1] * Tv.R[3 + j] + w[2] * Tv.R[6 + j];
      double* row = jacobians[0] + static_cast<size_t>(i) * kNumIntrinsics;
      for (int c = 0; c < kNumCameraIntrinsics; ++c) {
        row[c] = wr[0] * ps[0].v[c] + wr[1] * ps[1].v[c] + wr[2] * ps[2].v[c];
      }
      // dP_S/dsx = (0, x, 0), dP_S/dsz = (0, 0, z) (sensor_xz); 0 for image_v.
      row[kSX] = x_ ? wr[1] * x_[i] : 0.0;
      row[kSZ] = x_ ? wr[2] * v_[i] : 0.0;
    }
    if (jacobians[1] || jacobians[2]) {
      Eigen::Matrix<double, 2 * kPoseSize, 1> g = Eigen::Matrix<double, 2 * kPoseSize, 1>::Zero();
      for (int k = 0; k < 3; ++k) {
        const auto d = T.R[3 * k].v * psv[0] + T.R[3 * k + 1].v * psv[1] +
                       T.R[3 * k + 2].v * psv[2] + T.t[k].v;
        g += w[k] * d;
      }
      if (jacobians[1]) {
        double* row = jacobians[1] + static_cast<size_t>(i) * kPoseSize;
        for (int c = 0; c < kPoseSize; ++c) row[c] = g[c];
      }
      if (jacobians[2]) {
        double* row = jacobians[2] + static_cast<size_t>(i) * kPoseSize;
        for (int c = 0; c < kPoseSize; ++c) row[c] = g[kPoseSize + c];
      }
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
                                           bool reuse) const {
  DetectionRow row;
  row.v = v_[i];
  if (scale_ == nullptr || x_ != nullptr || !std::isfinite(scale_[i])) return row;
  ColumnRoot root;
  if (reuse) {
    root.found = std::isfinite(root_v_[i]);
    root.v = root_v_[i];
    root.slope = root_slope_[i];
  } else {
    const double start = std::isfinite(root_v_[i]) ? root_v_[i] : v_[i];
    root =
        FindColumnRoot(plate_, surface_, intrinsics, trig, plate_from_sensor, u_[i], v_[i], start);
    if (!root.found && start != v_[i]) {  // the warm start lost it: from the detection
      root = FindColumnRoot(plate_, surface_, intrinsics, trig, plate_from_sensor, u_[i], v_[i]);
    }
    root_v_[i] = root.found ? root.v : std::nan("");
    root_slope_[i] = root.slope;
  }
  if (!root.found) return row;
  row.v = root.v;
  row.slope = scale_[i];
  row.factor = scale_[i] / root.slope;
  row.offset = scale_[i] * (v_[i] - root.v);
  return row;
}

void ProfileCost::KeepRoots(double const* const* parameters, const double* roots) const {
  if (scale_ == nullptr || x_ != nullptr) return;
  SameRootParameters(parameters);
  for (int i = 0; i < n_; ++i) {
    root_v_[i] = roots[i];
    root_slope_[i] = std::isfinite(roots[i]) ? scale_[i] : std::nan("");
  }
}

void ProfileCost::DetectionScales(double const* const* parameters, double* scales,
                                  double* roots) const {
  const Rigid3<double> plate_from_sensor =
      PlateFromSensor(parameters[1], parameters[2], base_from_flange_);
  const SensorTrig<double> trig = SensorTrigOf(parameters[0]);
  // A detection-form cost keeps these roots (SameRootParameters records the parameters).
  const bool keep = scale_ != nullptr && x_ == nullptr;
  if (keep) SameRootParameters(parameters);
  for (int i = 0; i < n_; ++i) {
    if (x_) {  // sensor_xz: de/dz = sz w^T R (0, 0, 1), w = (dRef/dX, dRef/dY, -1)
      double p[3];
      SensorPointFromXz(parameters[0], x_[i], v_[i], p);
      Apply(plate_from_sensor, p, p);
      using J2 = ceres::Jet<double, 2>;
      const J2 ref = PlateHeight(plate_, J2(p[0], 0), J2(p[1], 1), surface_);
      const double* R = plate_from_sensor.R;
      scales[i] = parameters[0][kSZ] * (ref.v[0] * R[2] + ref.v[1] * R[5] - R[8]);
      continue;
    }
    const ColumnRoot root =
        FindColumnRoot(plate_, surface_, parameters[0], trig, plate_from_sensor, u_[i], v_[i]);
    scales[i] = root.found ? root.slope : std::nan("");
    if (roots) roots[i] = root.found ? root.v : std::nan("");
    if (keep) {  // the roots at these parameters, for an evaluation at them (the header)
      root_v_[i] = root.found ? root.v : std::nan("");
      root_slope_[i] = root.slope;
    }
  }
}

}  // namespace lpcal
