// The paper's merit function DEV (eq. 12) with its outlier gate (eq. 17):
//   e_i = Ref(X_R,i, Y_R,i) - Z_R,i  (exact plate unless another surface is given)
//   DEV = sqrt(mean over accepted i of e_i^2),   accepted: |e_i| < min(max_dz, max_dzf * DEV)
// The gate and DEV are iterated to a fixed point starting from the absolute gate max_dz.
#ifndef LPCAL_SOLVER_DEVIATION_H_
#define LPCAL_SOLVER_DEVIATION_H_

#include <vector>

#include "model/parameters.h"
#include "solver/calibration_options.h"
#include "solver/observations.h"

namespace lpcal {

// e_i for every observation of every `profile_stride`-th profile, in observation order
// (deterministic for any thread count).
std::vector<double> PlateResiduals(const Observations& obs, const ParamVector& params,
                                   const PlateGeometry& plate, const PlateSurface& surface,
                                   int threads, int profile_stride = 1);

struct DevSummary {
  double dev_mm = 0.0;
  double gate_mm = 0.0;  // the final threshold
  size_t accepted = 0;
  size_t rejected = 0;
  // Moments of the accepted deviations: the paper's Gaussian check (skewness 0, kurtosis 3).
  double mean_mm = 0.0, std_mm = 0.0, skewness = 0.0, kurtosis = 0.0;
};

DevSummary GatedDev(const std::vector<double>& residuals, const GateOptions& gate);

// The moments of the deviations with |e| < gate (NaN never counts; gate = infinity: every
// finite one): mean, std (population), skewness m3 / m2^1.5, kurtosis m4 / m2^2.
struct Moments {
  size_t count = 0;
  double mean = 0.0, std = 0.0, skewness = 0.0, kurtosis = 0.0;
};
Moments MomentsWithin(const std::vector<double>& e, double gate);

// Sum of e_i^2 and count over the points with |e_i| < threshold (on `surface`, the exact
// plate unless told): the paper's merit under a fixed gate, as Powell's method evaluates it.
// Summed per profile, then in profile order, so the same for any thread count.
struct GatedSum {
  double sum_sq = 0.0;
  size_t accepted = 0;
};
GatedSum GatedSquares(const Observations& obs, const ParamVector& params,
                      const PlateGeometry& plate, double threshold, int threads,
                      const PlateSurface& surface = PlateSurface());

// 1.4826 * median |e| (0 when empty): the noise level, robust to outliers and to points off
// the plate. Sets the automatic Huber scale (LM's stages, Powell's coarse start).
double RobustSigma(std::vector<double> residuals);

// Convenience: the exact-plate DEV of `params` over `obs`.
DevSummary ExactDev(const Observations& obs, const ParamVector& params,
                    const CalibrationOptions& options, int profile_stride = 1);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_DEVIATION_H_
