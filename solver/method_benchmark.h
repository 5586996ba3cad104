// Powell against Levenberg-Marquardt on the same data (the paper's Figure 10, for both).
//
// For every reduction factor ΔN×ΔM and repetition k, the hand-eye parameters that are free
// start at the configuration's values plus U(±rotation_spread_deg) on RX_SZ, RY_SZ, RZ_SZ and
// U(±translation_spread_mm) on X_SZ, Y_SZ, Z_SZ (seeded; repetition k has the same start for
// every method and factor), and each method calibrates from there. Per run: wall time of
// Calibrate() (setup and solve), evaluations, iterations, the method's own DEV (over the
// reduced points) and the DEV over every point of the data (exact plate, the configuration's
// gate; not timed), converged or not, and the parameters (errors when the truth is known).
// Per method and factor: medians of time and evaluations, and the spread that Figure 10 plots,
// sigma_T = sqrt(s_X^2 + s_Y^2 + s_Z^2) of the translations and sigma_R of the rotations, s the
// sample standard deviation over the converged repetitions, for the hand-eye (S-Z) and the
// plate (B-R) pose.
#ifndef LPCAL_SOLVER_METHOD_BENCHMARK_H_
#define LPCAL_SOLVER_METHOD_BENCHMARK_H_

#include <functional>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/scan_set.h"
#include "solver/calibrate.h"
#include "solver/calibration_options.h"
#include "solver/types.h"

namespace lpcal {

struct BenchmarkOptions {
  std::vector<ReductionOptions> reductions = {{8, 8}, {16, 8}, {32, 16}, {64, 32}, {128, 64}};
  std::vector<SolverMethod> methods = {SolverMethod::kLm, SolverMethod::kPowell};
  int repetitions = 8;
  double rotation_spread_deg = 5.0;    // Table 1's ±5°
  double translation_spread_mm = 7.5;  // and ±7.5 mm
  int seed = 1;
  std::string Check() const;  // empty if usable
};

struct BenchmarkRun {
  SolverMethod method = SolverMethod::kLm;
  ReductionOptions reduction;
  int repetition = 0;
  ParamVector start{};
  ParamVector values{};
  bool converged = false;
  std::vector<std::string> warnings;
  std::string kept_attempt;  // "plan", or the next try kept (solver/start_attempts.h)
  double seconds = 0.0;      // Calibrate(): setup and solve
  double seconds_solve = 0.0;
  long evaluations = 0;
  long jacobian_evaluations = 0;
  int iterations = 0;
  size_t points_used = 0;
  double dev_mm = 0.0;       // the method's result: over the reduced points
  double dev_full_mm = 0.0;  // over every point of the data
};

struct PoseSpread {
  double translation_mm = 0.0;  // sqrt(s_X^2 + s_Y^2 + s_Z^2)
  double rotation_deg = 0.0;
};

struct BenchmarkSummary {
  SolverMethod method = SolverMethod::kLm;
  ReductionOptions reduction;
  int runs = 0;
  int converged = 0;
  size_t points_used = 0;
  double median_seconds = 0.0;
  double median_evaluations = 0.0;
  double median_dev_full_mm = 0.0;
  double max_dev_full_mm = 0.0;
  PoseSpread hand_eye;  // S-Z, over the converged runs (NaN with fewer than 2)
  PoseSpread plate;     // B-R
  // With the truth: the largest error over the converged runs, as Euclidean norms.
  double max_hand_eye_translation_error_mm = 0.0;
  double max_hand_eye_rotation_error_deg = 0.0;
};

struct BenchmarkReport {
  BenchmarkOptions options;
  bool has_truth = false;
  ParamVector truth{};
  size_t points_in_data = 0;
  std::vector<BenchmarkRun> runs;
  std::vector<BenchmarkSummary> summaries;  // per factor, per method, in the options' order
  double seconds_total = 0.0;
};

using BenchmarkProgressFn = std::function<void(const BenchmarkRun&, int done, int total)>;

// config must pass Check() and options their Check() (CHECKed).
BenchmarkReport RunMethodBenchmark(const ScanSet& scans, const CalibrationOptions& config,
                                   const ParamVector* truth, const BenchmarkOptions& options,
                                   const BenchmarkProgressFn& progress = {});

// The summary of `method` at `reduction`, or nullptr.
const BenchmarkSummary* FindSummary(const BenchmarkReport& report, SolverMethod method,
                                    const ReductionOptions& reduction);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_METHOD_BENCHMARK_H_
