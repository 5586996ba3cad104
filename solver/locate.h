// Locating a plate with a finished calibration (the paper's section 5.3, Table 3; the
// periodic "is the cell still calibrated?" check of its introduction).
//
// The intrinsics and the hand-eye pose are held at the calibration's values; only the plate's
// pose q = (X_BR .. RZ_BR) is fitted, by the same staged solve as a calibration. Its
// uncertainty has two parts:
//   C_fit   the fit's own covariance over q (solver/covariance.h: robot estimate by default)
//   C_cal   the calibration's uncertainty carried over: the held parameters c were estimated
//           with covariance C_c (the calibration result's), and a change dc moves the fitted
//           pose by dq = K dc, K = -H_qq^-1 H_qc (H = J^T J at the located pose), so
//           C_cal = K C_c K^T
//   C = C_fit + C_cal, the std of each pose parameter its root.
#ifndef LPCAL_SOLVER_LOCATE_H_
#define LPCAL_SOLVER_LOCATE_H_

#include <Eigen/Core>
#include <atomic>
#include <vector>

#include "model/scan_set.h"
#include "solver/calibrate.h"

namespace lpcal {

// A covariance over named parameters (as read from a calibration result).
struct ParameterCovariance {
  std::vector<int> params;
  Eigen::MatrixXd matrix;
};

struct LocateResult {
  CalibrationResult fit;  // free: the plate's pose only
  bool has_calibration_covariance = false;
  Eigen::MatrixXd fit_covariance;          // 6 x 6, X_BR .. RZ_BR
  Eigen::MatrixXd calibration_covariance;  // 6 x 6 (zero without the calibration's)
  Eigen::MatrixXd covariance;              // their sum
  double Std(int k) const;                 // k = 0..5
};

// `options.values`: the calibration's intrinsics and hand-eye, the plate's initial pose;
// options.optimize is replaced (the plate's pose only). `calibration` may be null.
LocateResult LocatePlate(const ScanSet& scans, CalibrationOptions options,
                         const ParameterCovariance* calibration,
                         const IterationCallbackFn& on_iteration = {},
                         const std::atomic<bool>* cancel = nullptr);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_LOCATE_H_
