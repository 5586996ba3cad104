#include "solver/kernel_timing.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "solver/compressed_cost.h"
#include "solver/lm_calibration.h"
#include "solver/profile_cost.h"

namespace lpcal {

KernelTiming MeasureKernel(const Observations& obs, const ParamVector& values,
                           const CalibrationOptions& options, int threads) {
  using Clock = std::chrono::steady_clock;
  KernelTiming t;
  if (options.lm.blend_schedule_mm.empty()) return t;  // no final surface (refused options)
  t.points = obs.NumPoints();
  t.threads = ResolveThreads(threads);
  const PlateSurface surface(options.lm.blend_schedule_mm.back());
  const bool detection =
      options.lm.final_stage_residual == ResidualForm::kDetection && !obs.sensor_xz;
  const double* parameters[3] = {values.data() + kIntrinsicOffset, values.data() + kHandEyeOffset,
                                 values.data() + kPlateOffset};
  // The scales s_i (the detection form's) at these values, as the final stage takes them.
  std::vector<double> scales(obs.NumPoints(), std::nan(""));
  std::vector<std::unique_ptr<ProfileCost>> costs(obs.profiles.size());
  std::vector<std::unique_ptr<CompressedCost>> compressed(obs.profiles.size());
  const std::vector<std::vector<int>> held = HeldColumns(options.optimize);  // the final stage's
  ParallelFor(obs.profiles.size(), t.threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const ProfileObservation& p = obs.profiles[k];
      const std::unique_ptr<ProfileCost> probe(ProfileCost::Of(obs, p, options.plate, surface));
      if (detection) probe->DetectionScales(parameters, scales.data() + p.begin);
      costs[k].reset(ProfileCost::Of(obs, p, options.plate, surface, PointLoss::Squared(),
                                     detection ? scales.data() + p.begin : nullptr));
      compressed[k] = std::make_unique<CompressedCost>(
          ProfileCost::Of(obs, p, options.plate, surface, PointLoss::Squared(),
                          detection ? scales.data() + p.begin : nullptr),
          held);
    }
  });
  auto pass = [&](bool jacobian, bool compress) {
    const Clock::time_point t0 = Clock::now();
    ParallelFor(obs.profiles.size(), t.threads, [&](size_t begin, size_t end) {
      std::vector<double> r, j0, j1, j2;
      for (size_t k = begin; k < end; ++k) {
        const ceres::CostFunction* cost =
            compress ? static_cast<const ceres::CostFunction*>(compressed[k].get())
                     : costs[k].get();
        const size_t n = static_cast<size_t>(cost->num_residuals());
        r.resize(n);
        j0.resize(n * kNumIntrinsics);
        j1.resize(n * kPoseSize);
        j2.resize(n * kPoseSize);
        double* jac[3] = {j0.data(), j1.data(), j2.data()};
        // Timing only: a block that fails to evaluate (non-finite) still took its time.
        static_cast<void>(cost->Evaluate(parameters, r.data(), jacobian ? jac : nullptr));
      }
    });
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  t.residual_s = pass(false, false);
  t.jacobian_s = pass(true, false);  // the roots kept by the residual pass
  pass(false, true);                 // the compressed costs' roots
  t.compressed_s = pass(true, true);
  return t;
}

}  // namespace lpcal
