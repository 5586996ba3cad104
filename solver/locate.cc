#include "solver/locate.h"

#include <Eigen/Dense>
#include <cmath>

#include "solver/covariance.h"

namespace lpcal {

double LocateResult::Std(int k) const {
  if (covariance.rows() != kPoseSize) return std::nan("");
  return std::sqrt(std::max(0.0, covariance(k, k)));
}

LocateResult LocatePlate(const ScanSet& scans, CalibrationOptions options,
                         const ParameterCovariance* calibration,
                         const IterationCallbackFn& on_iteration, const std::atomic<bool>* cancel) {
  for (int i = 0; i < kNumParams; ++i) options.optimize[i] = i >= kPlateOffset;
  LocateResult out;
  out.fit = Calibrate(scans, options, on_iteration, cancel);
  const CovarianceEstimate& c = out.fit.covariance;
  out.fit_covariance = Eigen::MatrixXd::Zero(kPoseSize, kPoseSize);
  out.calibration_covariance = Eigen::MatrixXd::Zero(kPoseSize, kPoseSize);
  if (!c.computed || c.params.size() != static_cast<size_t>(kPoseSize)) {
    out.covariance = out.fit_covariance * std::nan("");
    return out;
  }
  out.fit_covariance = c.Chosen();
  if (calibration && !calibration->params.empty()) {
    // H at the located pose, over every parameter: the fit's own (Calibrate accumulated it
    // for the fit's covariance, held parameters included).
    const Eigen::MatrixXd& H = c.information;
    const int m = static_cast<int>(calibration->params.size());
    const Eigen::MatrixXd Hqq = H.block(kPlateOffset, kPlateOffset, kPoseSize, kPoseSize);
    Eigen::MatrixXd Hqc(kPoseSize, m);
    for (int b = 0; b < m; ++b)
      Hqc.col(b) = H.block(kPlateOffset, calibration->params[b], kPoseSize, 1);
    const Eigen::MatrixXd K = -Hqq.ldlt().solve(Hqc);
    out.calibration_covariance = K * calibration->matrix * K.transpose();
    out.has_calibration_covariance = true;
  }
  out.covariance = out.fit_covariance + out.calibration_covariance;
  return out;
}

}  // namespace lpcal
