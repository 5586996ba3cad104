#include "solver/method_benchmark.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>

#include "solver/deviation.h"
#include "solver/median.h"
#include "solver/observations.h"
#include "solver/uniform.h"

namespace lpcal {

namespace {

// Sample standard deviation (n - 1), NaN with fewer than two values.
double SampleStd(const std::vector<double>& x) {
  if (x.size() < 2) return std::nan("");
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

// sqrt(s_0^2 + s_1^2 + s_2^2) of parameters first, first+1, first+2 over the runs.
double SpreadNorm(const std::vector<const BenchmarkRun*>& runs, int first) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const BenchmarkRun* r : runs) v.push_back(r->values[first + k]);
    const double s = SampleStd(v);
    sum += s * s;
  }
  return std::sqrt(sum);
}

double ErrorNorm(const ParamVector& a, const ParamVector& b, int first) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) sum += (a[first + k] - b[first + k]) * (a[first + k] - b[first + k]);
  return std::sqrt(sum);
}

}  // namespace

std::string BenchmarkOptions::Check() const {
  std::ostringstream err;
  if (reductions.empty()) err << "no reduction factor; ";
  for (const ReductionOptions& r : reductions) {
    if (r.dN < 1 || r.dM < 1) err << "reduction factors must be >= 1; ";
  }
  if (methods.empty()) err << "no method; ";
  if (repetitions < 1) err << "repetitions must be >= 1; ";
  if (!(rotation_spread_deg >= 0.0) || !(translation_spread_mm >= 0.0))
    err << "the start spreads must be >= 0; ";
  if (seed < 0) err << "seed must be >= 0; ";
  return err.str();
}

const BenchmarkSummary* FindSummary(const BenchmarkReport& report, SolverMethod method,
                                    const ReductionOptions& reduction) {
  for (const BenchmarkSummary& s : report.summaries) {
    if (s.method == method && s.reduction.dN == reduction.dN && s.reduction.dM == reduction.dM)
      return &s;
  }
  return nullptr;
}

BenchmarkReport RunMethodBenchmark(const ScanSet& scans, const CalibrationOptions& config,
                                   const ParamVector* truth, const BenchmarkOptions& options,
                                   const BenchmarkProgressFn& progress) {
  const std::string config_error = config.Check();
  CHECK(config_error.empty()) << config_error;
  const std::string error = options.Check();
  CHECK(error.empty()) << error;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  BenchmarkReport report;
  report.options = options;
  report.has_truth = truth != nullptr;
  if (truth) report.truth = *truth;
  report.points_in_data = scans.NumPoints();

  // The starts: repetition k's hand-eye offsets, drawn in a fixed order.
  std::mt19937_64 rng(static_cast<uint64_t>(options.seed));
  std::vector<ParamVector> starts;
  for (int k = 0; k < options.repetitions; ++k) {
    ParamVector start = config.values;
    const std::array<double, kPoseSize> offset =
        PoseOffset(options.translation_spread_mm, options.rotation_spread_deg, &rng);
    for (int k = 0; k < kPoseSize; ++k) {
      if (config.optimize[kHandEyeOffset + k]) start[kHandEyeOffset + k] += offset[k];
    }
    starts.push_back(start);
  }
  // Every point of the data, for the DEV that does not depend on the reduction.
  const Observations full = BuildObservations(scans, config.clip, ReductionOptions{});

  const int total =
      static_cast<int>(options.reductions.size() * options.methods.size()) * options.repetitions;
  for (const ReductionOptions& reduction : options.reductions) {
    for (int k = 0; k < options.repetitions; ++k) {
      for (const SolverMethod method : options.methods) {  // side by side, start by start
        CalibrationOptions o = config;
        o.method = method;
        o.reduction = reduction;
        o.values = starts[k];
        o.lm.dev_every_iteration = false;  // a log line, not part of the method
        const CalibrationResult r = Calibrate(scans, o);
        BenchmarkRun run;
        run.method = method;
        run.reduction = reduction;
        run.repetition = k;
        run.start = starts[k];
        run.values = r.values;
        run.converged = r.converged;
        run.warnings = r.warnings;
        run.kept_attempt = r.KeptAttempt();
        run.seconds = r.seconds_total;
        run.seconds_solve = r.seconds_solve;
        run.evaluations = r.evaluations;
        run.jacobian_evaluations = r.jacobian_evaluations;
        run.iterations = r.iterations;
        run.points_used = r.points_used;
        run.dev_mm = r.dev_mm;
        run.dev_full_mm = ExactDev(full, r.values, config).dev_mm;
        report.runs.push_back(run);
        if (progress) progress(report.runs.back(), static_cast<int>(report.runs.size()), total);
      }
    }
  }

  for (const ReductionOptions& reduction : options.reductions) {
    for (const SolverMethod method : options.methods) {
      BenchmarkSummary s;
      s.method = method;
      s.reduction = reduction;
      std::vector<double> seconds, evaluations, devs;
      std::vector<const BenchmarkRun*> good;
      for (const BenchmarkRun& r : report.runs) {
        if (r.method != method || r.reduction.dN != reduction.dN || r.reduction.dM != reduction.dM)
          continue;
        ++s.runs;
        s.points_used = r.points_used;
        seconds.push_back(r.seconds);
        evaluations.push_back(static_cast<double>(r.evaluations));
        devs.push_back(r.dev_full_mm);
        s.max_dev_full_mm = std::max(s.max_dev_full_mm, r.dev_full_mm);
        if (r.converged) {
          ++s.converged;
          good.push_back(&r);
        }
      }
      s.median_seconds = Median(seconds);
      s.median_evaluations = Median(evaluations);
      s.median_dev_full_mm = Median(devs);
      s.hand_eye = {SpreadNorm(good, kHandEyeOffset), SpreadNorm(good, kHandEyeOffset + 3)};
      s.plate = {SpreadNorm(good, kPlateOffset), SpreadNorm(good, kPlateOffset + 3)};
      if (truth) {
        for (const BenchmarkRun* r : good) {
          s.max_hand_eye_translation_error_mm = std::max(
              s.max_hand_eye_translation_error_mm, ErrorNorm(r->values, *truth, kHandEyeOffset));
          s.max_hand_eye_rotation_error_deg = std::max(
              s.max_hand_eye_rotation_error_deg, ErrorNorm(r->values, *truth, kHandEyeOffset + 3));
        }
      }
      report.summaries.push_back(s);
    }
  }
  report.seconds_total = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace lpcal
