// The floor of one full-density evaluation: the final stage's cost functions (the detection
// form on the last blend width, solver/profile_cost.h) evaluated over every profile at given
// values, outside Ceres, timed — what `lpcal bench --single` sets beside the time each
// stage's evaluations took inside Ceres (docs/benchmarks.md, "Where the time goes").
//   residual pass   every point's residual, its Newton root from the detection (cold)
//   Jacobian pass   every point's residual and its 26 derivatives (the roots kept from the
//                   residual pass: what Ceres' Jacobian evaluation after an accepted step does)
//   compressed      the same Jacobian pass returned compressed (solver/compressed_cost.h)
// Per point the work is the transform chain, the plate's height and slope, the Newton root
// (2-3 steps from the detection, one from a kept root) and the Jets of the chain rule
// (profile_cost.h: the sensor point's intrinsic Jacobian through a Jet<6> and a Jet<5>,
// model/profilometer.h, and a Jet<2> over the plate's slope).
#ifndef LPCAL_SOLVER_KERNEL_TIMING_H_
#define LPCAL_SOLVER_KERNEL_TIMING_H_

#include <cstddef>

#include "model/parameters.h"
#include "solver/calibration_options.h"
#include "solver/observations.h"

namespace lpcal {

struct KernelTiming {
  size_t points = 0;
  int threads = 1;
  double residual_s = 0.0;    // wall time of the residual pass
  double jacobian_s = 0.0;    // of the Jacobian pass
  double compressed_s = 0.0;  // of the compressed Jacobian pass
};

// Zero points (nothing timed) when the options have no blend schedule.
KernelTiming MeasureKernel(const Observations& obs, const ParamVector& values,
                           const CalibrationOptions& options, int threads);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_KERNEL_TIMING_H_
