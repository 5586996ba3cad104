#include "solver/basin_benchmark.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>

#include "solver/calibrate.h"
#include "solver/median.h"
#include "solver/uniform.h"

namespace lpcal {

namespace {

bool IsRotation(int i) {
  return (i >= kHandEyeOffset + 3 && i < kHandEyeOffset + kPoseSize) ||
         (i >= kPlateOffset + 3 && i < kPlateOffset + kPoseSize);
}

}  // namespace

int BasinReport::Count(BasinOutcome outcome) const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(),
                                        [&](const BasinRun& r) { return r.outcome == outcome; }));
}

const char* ToString(BasinOutcome value) {
  switch (value) {
    case BasinOutcome::kReached:
      return "reached the truth";
    case BasinOutcome::kNotConverged:
      return "not converged";
    case BasinOutcome::kConvergedElsewhere:
      return "CONVERGED ELSEWHERE";
  }
  return "?";
}

std::string BasinOptions::Check() const {
  std::ostringstream err;
  if (starts < 1) err << "starts must be >= 1; ";
  if (!(rotation_spread_deg >= 0.0) || !(translation_spread_mm >= 0.0))
    err << "the start spreads must be >= 0; ";
  if (!hand_eye && !plate) err << "no pose to offset (hand-eye, plate); ";
  if (seed < 0) err << "seed must be >= 0; ";
  if (!(max_std_ratio > 0.0)) err << "max_std_ratio must be > 0; ";
  return err.str();
}

BasinReport RunBasinBenchmark(const ScanSet& scans, const CalibrationOptions& config,
                              const ParamVector& truth, const BasinOptions& options,
                              const BasinProgressFn& progress) {
  const std::string config_error = config.Check();
  CHECK(config_error.empty()) << config_error;
  const std::string error = options.Check();
  CHECK(error.empty()) << error;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  BasinReport report;
  report.options = options;
  std::mt19937_64 rng(static_cast<uint64_t>(options.seed));
  std::vector<double> seconds;
  for (int k = 0; k < options.starts; ++k) {
    CalibrationOptions o = config;
    o.uncertainty.enabled = true;  // the verdict needs the reported std
    // The start: every number of the chosen poses drawn (free or not, so that run k's start
    // does not depend on which are free), applied to the free ones.
    for (int pose = 0; pose < 2; ++pose) {
      const int first = pose == 0 ? kHandEyeOffset : kPlateOffset;
      if (!(pose == 0 ? options.hand_eye : options.plate)) continue;
      if (pose == 0) o.hand_eye_start = StartSource::kGiven;
      if (pose == 1) o.plate_start = StartSource::kGiven;
      const std::array<double, kPoseSize> offset =
          PoseOffset(options.translation_spread_mm, options.rotation_spread_deg, &rng);
      for (int k = 0; k < kPoseSize; ++k) {
        if (config.optimize[first + k]) o.values[first + k] = truth[first + k] + offset[k];
      }
    }
    const CalibrationResult r = Calibrate(scans, o);
    BasinRun run;
    run.index = k;
    run.start = o.values;
    run.values = r.values;
    run.converged = r.converged;
    run.dev_mm = r.dev_mm;
    run.seconds = r.seconds_total;
    run.kept = r.KeptAttempt();
    for (int i = 0; i < kNumParams; ++i) {
      if (!r.optimized[i]) continue;
      double d = r.values[i] - truth[i];
      if (IsRotation(i)) d = std::remainder(d, 360.0);
      const double s = r.covariance.Std(i);
      const double ratio =
          std::isfinite(s) && s > 0.0 ? std::abs(d) / s : std::numeric_limits<double>::infinity();
      if (run.worst_param < 0 || ratio > run.worst_std_ratio) {
        run.worst_param = i;
        run.worst_std_ratio = ratio;
      }
    }
    const bool at_truth = run.worst_param >= 0 && run.worst_std_ratio <= options.max_std_ratio;
    run.outcome = !r.converged ? BasinOutcome::kNotConverged
                  : at_truth   ? BasinOutcome::kReached
                               : BasinOutcome::kConvergedElsewhere;
    seconds.push_back(run.seconds);
    report.runs.push_back(run);
    if (progress) progress(report.runs.back(), k + 1, options.starts);
  }
  report.median_seconds = Median(seconds);
  report.min_seconds = *std::min_element(seconds.begin(), seconds.end());
  report.max_seconds = *std::max_element(seconds.begin(), seconds.end());
  report.seconds_total = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace lpcal
