#include "solver/gum_budget.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "model/transform_chain.h"
#include "solver/detection_noise.h"

namespace lpcal {

GumBudget ComputeGumBudget(const ScanSet& scans, const Observations& obs, const ParamVector& values,
                           const CovarianceEstimate& covariance, const CalibrationOptions& options,
                           int scan, double u_px, double v_px) {
  GumBudget g;
  if (scans.scans.empty()) return g;
  const UncertaintyOptions& uo = options.uncertainty;
  const bool xz = scans.SensorXz();
  if (xz) {  // the middle of the line (x = 0) at the median range of the data
    std::vector<double> z(obs.v);
    g.u_px = 0.0;
    g.v_px = 0.0;
    if (!z.empty()) {
      std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
      g.v_px = z[z.size() / 2];
    }
  } else {
    g.u_px = 0.5 * (scans.width - 1);
    g.v_px = 0.5 * ((scans.height > 0 ? scans.height : 2.0 * values[kCV] + 1.0) - 1);
  }
  if (std::isfinite(u_px)) g.u_px = u_px;
  if (std::isfinite(v_px)) g.v_px = v_px;
  if (scan >= 0) {
    g.scan = std::min(scan, static_cast<int>(scans.scans.size()) - 1);
  } else {  // the scan whose middle profile sees the image centre nearest the plate's top
    double best = 1e300;
    for (size_t k = 0; k < scans.scans.size(); ++k) {
      const Scan& sk = scans.scans[k];
      double q[3];
      PlatePointOf(xz, values.data() + kIntrinsicOffset, values.data() + kHandEyeOffset,
                   values.data() + kPlateOffset, sk.base_from_flange[sk.NumProfiles() / 2], g.u_px,
                   g.v_px, q);
      if (std::abs(q[2]) < best) {
        best = std::abs(q[2]);
        g.scan = static_cast<int>(k);
      }
    }
  }
  const Scan& s = scans.scans[g.scan];
  g.profile = static_cast<int>(s.NumProfiles() / 2);
  const Rigid3<double>& base_from_flange = s.base_from_flange[g.profile];

  // Sensitivities: one Jet over the parameters and u, v (sensor_xz: x, z).
  constexpr int N = kNumParams + 2;
  using J = ceres::Jet<double, N>;
  J p[kNumParams];
  for (int i = 0; i < kNumParams; ++i) p[i] = J(values[i], i);
  J point[3];
  PlatePointOf(xz, p + kIntrinsicOffset, p + kHandEyeOffset, p + kPlateOffset, base_from_flange,
               J(g.u_px, kNumParams), J(g.v_px, kNumParams + 1), point);
  for (int a = 0; a < 3; ++a) {
    g.point_mm[a] = point[a].a;
    for (int i = 0; i < kNumParams; ++i) g.c_param[a][i] = point[a].v[i];
    g.c_u[a] = point[a].v[kNumParams];
    g.c_v[a] = point[a].v[kNumParams + 1];
  }

  // sensor_xz: x is the sensor's own output; its error along the line moves the point along
  // the plate, not counted (0).
  g.u_u_px = xz ? 0.0 : uo.u_u_px;
  if (uo.u_v_px >= 0.0) {
    g.u_v_px = uo.u_v_px;
  } else if (covariance.computed) {  // the result's one sigma_v (solver/covariance.h)
    g.u_v_from_data = true;
    g.u_v_px = covariance.sigma_v_px;
    g.u_v_points = covariance.sigma_v_triplets;
  } else {
    g.u_v_from_data = true;
    const DetectionNoise n = MeasureDetectionNoise(obs, values, options.plate, options.lm.threads);
    g.u_v_px = n.sigma_v;
    g.u_v_points = n.triplets;
  }
  g.u_robot_mm = uo.u_robot_mm;
  g.u_robot_deg = uo.u_robot_deg;
  g.u_jitter_mm = uo.u_jitter_mm;

  // The lever from the sensor's origin to the point, in {R}.
  double p_s[3];
  if (xz) {
    SensorPointFromXz(values.data() + kIntrinsicOffset, g.u_px, g.v_px, p_s);
  } else {
    SensorPointFromPixel<double>(values.data() + kIntrinsicOffset, g.u_px, g.v_px, p_s);
  }
  const Rigid3<double> base_from_sensor =
      Compose(base_from_flange, RigidFromPose(values.data() + kHandEyeOffset));
  const Rigid3<double> base_from_plate = RigidFromPose(values.data() + kPlateOffset);
  double lever_b[3], lever_r[3];
  for (int r = 0; r < 3; ++r) {
    lever_b[r] = base_from_sensor.R[3 * r] * p_s[0] + base_from_sensor.R[3 * r + 1] * p_s[1] +
                 base_from_sensor.R[3 * r + 2] * p_s[2];
  }
  for (int r = 0; r < 3; ++r) {  // R_BR^T lever_B
    lever_r[r] = base_from_plate.R[r] * lever_b[0] + base_from_plate.R[3 + r] * lever_b[1] +
                 base_from_plate.R[6 + r] * lever_b[2];
  }
  const double l2 = lever_r[0] * lever_r[0] + lever_r[1] * lever_r[1] + lever_r[2] * lever_r[2];
  const double ur = uo.u_robot_deg * kDegToRad;
  // robot_model "arm": the arm's error at this pose (the header), per axis of {R}; NaN when the
  // arm model does not reach the pose (the covariance is then refused too).
  Eigen::Matrix3d arm_r = Eigen::Matrix3d::Zero();
  if (uo.robot_model == RobotErrorModel::kArm) {
    g.robot_arm = true;
    std::vector<JointAngles> q;
    size_t failed = 0;
    const std::vector<Rigid3<double>> along(s.base_from_flange.begin(),
                                            s.base_from_flange.begin() + g.profile + 1);
    if (JointsAlongPoses(uo.arm, along, uo.arm_branch, &q, &failed)) {
      const Rigid3<double> flange_from_sensor = RigidFromPose(values.data() + kHandEyeOffset);
      const ArmErrorMatrix A = ArmErrorPerStd(uo, q.back(), flange_from_sensor.t);
      // delta = t + omega x l = [I | -[l]x] eta, l the lever in {B}; then into {R}.
      Eigen::Matrix<double, 3, 6> M;
      M.leftCols<3>().setIdentity();
      M.rightCols<3>() << 0.0, lever_b[2], -lever_b[1], -lever_b[2], 0.0, lever_b[0], lever_b[1],
          -lever_b[0], 0.0;
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_br(base_from_plate.R);
      arm_r = R_br.transpose() * M * A * A.transpose() * M.transpose() * R_br;
    } else {
      arm_r.setConstant(std::nan(""));
    }
  }

  g.covariance_estimate = covariance.estimate;
  const Eigen::MatrixXd* C = covariance.computed ? &covariance.Chosen() : nullptr;
  double sum_det = 0.0, sum_rob = 0.0, sum_tp = 0.0, sum_st = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double det = std::pow(g.c_u[a] * g.u_u_px, 2) + std::pow(g.c_v[a] * g.u_v_px, 2);
    const double rob = uo.u_robot_mm * uo.u_robot_mm + ur * ur * (l2 - lever_r[a] * lever_r[a]) +
                       uo.u_jitter_mm * uo.u_jitter_mm + arm_r(a, a);
    // Transformation: c_p (C - C_stated) c_p^T (C holds the stated part: the line below).
    const size_t p = covariance.params.size();
    const bool stated = C && covariance.stated.rows() == static_cast<Eigen::Index>(p);
    double tp = 0.0;
    if (C) {
      for (size_t i = 0; i < p; ++i) {
        for (size_t j = 0; j < p; ++j) {
          const double cij = (*C)(i, j) - (stated ? covariance.stated(i, j) : 0.0);
          tp += g.c_param[a][covariance.params[i]] * cij * g.c_param[a][covariance.params[j]];
        }
      }
    }
    tp = std::max(0.0, tp);
    // Stated: sum_q (dP/dq + c_p S_q)^2 u_q^2, the point's total derivative with respect to
    // the fixed value q (directly and through the fit's response S).
    double st = 0.0;
    if (stated) {
      for (Eigen::Index q = 0; q < covariance.stated_u.size(); ++q) {
        if (!(covariance.stated_u[q] > 0.0)) continue;
        // The plate's tolerances (q >= kNumParams) do not move the point itself.
        double total = q < kNumParams ? g.c_param[a][q] : 0.0;
        for (size_t i = 0; i < p; ++i) {
          total += g.c_param[a][covariance.params[i]] * covariance.stated_sensitivity(i, q);
        }
        st += std::pow(total * covariance.stated_u[q], 2);
      }
    }
    g.detection[a] = std::sqrt(det);
    g.robot[a] = std::sqrt(rob);
    g.transformation[a] = std::sqrt(tp);
    g.stated[a] = std::sqrt(st);
    g.combined[a] = std::sqrt(det + rob + tp + st);
    sum_det += det;
    sum_rob += rob;
    sum_tp += tp;
    sum_st += st;
  }
  g.detection[3] = std::sqrt(sum_det);
  g.robot[3] = std::sqrt(sum_rob);
  g.transformation[3] = std::sqrt(sum_tp);
  g.stated[3] = std::sqrt(sum_st);
  g.combined[3] = std::sqrt(sum_det + sum_rob + sum_tp + sum_st);
  g.computed = true;
  return g;
}

}  // namespace lpcal
