// The basin of convergence (issue 13): how far off the hand-eye and plate starts may be.
//
// From one data set with a known truth (a simulation), `starts` calibrations each start from
//   start_i = truth_i + U(-s_i, s_i)     for every free parameter i of the chosen poses,
// s_i = rotation_spread_deg for the rotations and translation_spread_mm for the translations
// (the intrinsics and every other parameter at the configuration's values), drawn in a fixed
// order from a seeded 64-bit Mersenne twister (solver/uniform.h). Each is a whole Calibrate()
// with the configuration's options (fallbacks, pitch search), its uncertainty always on. The
// plate's exact twins (a half turn, and quarter turns where no scan sees an edge) fit alike;
// the fit keeps the one nearest the start, the truth's own for rotation spreads below 45 deg.
//
// A run reached the truth when it converged and every free parameter lies within
// max_std_ratio of its reported std from the truth,
//   |x_i - x_i^true| <= max_std_ratio * std_i     (rotations compared modulo 360 deg),
// with every std finite. A run that converged but did not reach the truth is "converged
// elsewhere": the silent wrong minimum issue 13 forbids. The rest are not converged (exit 1).
#ifndef LPCAL_SOLVER_BASIN_BENCHMARK_H_
#define LPCAL_SOLVER_BASIN_BENCHMARK_H_

#include <functional>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/scan_set.h"
#include "solver/calibration_options.h"

namespace lpcal {

struct BasinOptions {
  int starts = 20;
  double rotation_spread_deg = 30.0;    // issue 13's +-30 deg ...
  double translation_spread_mm = 50.0;  // ... and +-50 mm
  bool hand_eye = true;                 // offset the hand-eye pose's free parameters
  bool plate = true;                    // and the plate pose's
  int seed = 1;
  // 3 std: a run at the right minimum lies this far out on one of ~18 parameters about 5 %
  // of the time under Gaussian errors; a wrong minimum (a pitch over, a tilt) lies tens to
  // thousands of std off.
  double max_std_ratio = 3.0;
  std::string Check() const;  // empty if usable
};

enum class BasinOutcome { kReached, kNotConverged, kConvergedElsewhere };
const char* ToString(BasinOutcome value);

struct BasinRun {
  int index = 0;
  ParamVector start{};
  ParamVector values{};
  BasinOutcome outcome = BasinOutcome::kNotConverged;
  bool converged = false;
  int worst_param = -1;          // the free parameter farthest from the truth in std
  double worst_std_ratio = 0.0;  // |x - truth| / std there (inf when a std is not finite)
  double dev_mm = 0.0;
  double seconds = 0.0;  // the whole Calibrate(), uncertainty included
  std::string kept;      // the attempt kept ("plan", "automatic start", ...)
};

struct BasinReport {
  BasinOptions options;
  std::vector<BasinRun> runs;
  int Count(BasinOutcome outcome) const;  // runs with that outcome
  double median_seconds = 0.0;
  double min_seconds = 0.0;
  double max_seconds = 0.0;
  double seconds_total = 0.0;
};

using BasinProgressFn = std::function<void(const BasinRun&, int done, int total)>;

// config must pass Check(), options theirs (CHECKed).
BasinReport RunBasinBenchmark(const ScanSet& scans, const CalibrationOptions& config,
                              const ParamVector& truth, const BasinOptions& options,
                              const BasinProgressFn& progress = {});

}  // namespace lpcal

#endif  // LPCAL_SOLVER_BASIN_BENCHMARK_H_
