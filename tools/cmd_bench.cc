#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "io/atomic_file.h"
#include "io/benchmark_io.h"
#include "io/config_io.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "solver/basin_benchmark.h"
#include "solver/calibrate.h"
#include "solver/kernel_timing.h"
#include "solver/method_benchmark.h"
#include "solver/observations.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

namespace {

double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

// --single: one calibration with the configuration's method, timed.
int RunSingle(const ScanSet& scans, const CalibrationOptions& options, double read_s,
              double rss_after_read) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const CalibrationResult r = Calibrate(scans, options);
  const double total_s = std::chrono::duration<double>(Clock::now() - t0).count() + read_s;
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const double cpu_s =
      u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  std::printf("method            %s\n", ToString(r.method));
  std::printf("points            %zu (used %zu)\n", r.points_in_data, r.points_used);
  std::printf("read scans        %.2f s (peak RSS after reading %.0f MiB)\n", read_s,
              rss_after_read);
  std::printf(
      "calibrate         %.2f s (setup %.2f s, solve %.2f s), %d iterations in %zu stages, "
      "%ld evaluations\n",
      r.seconds_total, r.seconds_setup, r.seconds_solve, r.iterations, r.stages.size(),
      r.evaluations);
  std::printf("wall time total   %.2f s, CPU time %.2f s, threads %d\n", total_s, cpu_s,
              options.lm.threads);
  std::printf("peak memory       %.0f MiB (max RSS)\n", PeakRssMiB());
  std::printf("DEV               %.5f mm, %s\n", r.dev_mm,
              r.converged ? "converged" : "NOT converged");
  // Where the time goes (docs/benchmarks.md): each stage's share inside Ceres (its residual
  // and Jacobian evaluations, linear solver, the rest: Ceres' bookkeeping and the log's DEV)
  // and outside it (scales, loss, problem set-up, the DEV after the stage); then the floor.
  std::printf("\n%-6s %8s %8s %6s %6s %9s %9s %8s %8s %9s %8s\n", "stage", "blend", "points",
              "iter", "evals", "resid s", "jacob s", "linsol s", "other s", "outside s", "total s");
  for (size_t k = 0; k < r.stages.size(); ++k) {
    const StageRecord& s = r.stages[k];
    const double other =
        s.seconds_minimizer - s.seconds_residuals - s.seconds_jacobians - s.seconds_linear_solver;
    std::printf("%-6zu %8.4g %8zu %6d %6ld %9.2f %9.2f %8.2f %8.2f %9.2f %8.2f\n", k,
                s.blend_mm > 0.0 ? s.blend_mm : s.blur_mm,
                r.points_in_data / static_cast<size_t>(std::max(1, s.profile_stride)), s.iterations,
                s.evaluations, s.seconds_residuals, s.seconds_jacobians, s.seconds_linear_solver,
                other, s.seconds - s.seconds_minimizer, s.seconds);
  }
  double stages_s = 0.0;
  for (const StageRecord& s : r.stages) stages_s += s.seconds;
  std::printf("between stages    %.2f s (gauge and pitch-shift searches, start attempts)\n",
              r.seconds_solve - stages_s);
  std::printf("uncertainty       %.2f s\n", r.seconds_uncertainty);
  if (r.refused) return 1;  // nothing calibrated: no floor to set beside it
  const Observations obs = BuildObservations(scans, options.clip, options.reduction);
  const KernelTiming k = MeasureKernel(obs, r.values, options, options.lm.threads);
  const double ns = 1e9 * k.threads / static_cast<double>(std::max<size_t>(1, k.points));
  std::printf(
      "floor (final stage's costs outside Ceres, %zu points, %d threads): residuals %.2f s "
      "(%.0f ns/point/thread), Jacobian %.2f s (%.0f ns), compressed Jacobian %.2f s (%.0f ns)\n",
      k.points, k.threads, k.residual_s, ns * k.residual_s, k.jacobian_s, ns * k.jacobian_s,
      k.compressed_s, ns * k.compressed_s);
  return r.converged ? 0 : 1;
}

// --basin: seeded far starts around the truth (solver/basin_benchmark.h).
int RunBasin(const ScanSet& scans, const CalibrationOptions& options, const ParamVector& truth,
             const BasinOptions& basin) {
  std::printf("%5s  %-20s %9s  %-8s %9s  %8s  %s\n", "start", "outcome", "DEV_mm", "farthest",
              "std_off", "seconds", "kept");
  const BasinReport report =
      RunBasinBenchmark(scans, options, truth, basin, [](const BasinRun& r, int done, int total) {
        std::printf("%5d  %-20s %9.5f  %-8s %9.2f  %8.1f  %s\n", r.index + 1, ToString(r.outcome),
                    r.dev_mm, r.worst_param >= 0 ? ParamName(r.worst_param) : "-",
                    r.worst_std_ratio, r.seconds, r.kept.c_str());
        std::fflush(stdout);
        std::fprintf(stderr, "[%d/%d] %s\n", done, total, ToString(r.outcome));
      });
  std::printf(
      "basin: %d of %d starts reached the truth (every free parameter within %.3g reported std),"
      " %d not converged, %d converged elsewhere; starts within +-%.3g deg / +-%.3g mm (%s%s%s),"
      " seed %d\n",
      report.Count(BasinOutcome::kReached), basin.starts, basin.max_std_ratio,
      report.Count(BasinOutcome::kNotConverged), report.Count(BasinOutcome::kConvergedElsewhere),
      basin.rotation_spread_deg, basin.translation_spread_mm, basin.hand_eye ? "hand-eye" : "",
      basin.hand_eye && basin.plate ? ", " : "", basin.plate ? "plate" : "", basin.seed);
  std::printf(
      "per calibration (with its uncertainty): median %.1f s, range %.1f-%.1f s; %.0f s in all\n",
      report.median_seconds, report.min_seconds, report.max_seconds, report.seconds_total);
  // A run reported converged at a wrong place is the one outcome a user cannot see: exit 1.
  return report.Count(BasinOutcome::kConvergedElsewhere) > 0 ? 1 : 0;
}

BasinOptions ParseBasin(const Args& args) {
  BasinOptions b;
  b.starts = args.GetInt("starts");
  b.max_std_ratio = args.GetDouble("within");
  b.seed = args.GetInt("seed");
  if (args.Has("rotation-spread")) b.rotation_spread_deg = args.GetDouble("rotation-spread");
  if (args.Has("translation-spread"))
    b.translation_spread_mm = args.GetDouble("translation-spread");
  b.hand_eye = b.plate = false;
  for (const std::string& item : CommaItems(args.Get("poses"))) {
    if (item == "hand-eye") {
      b.hand_eye = true;
    } else if (item == "plate") {
      b.plate = true;
    } else {
      throw UsageError("--poses: \"" + item + "\" is not hand-eye or plate");
    }
  }
  const std::string error = b.Check();
  if (!error.empty()) throw UsageError(error);
  return b;
}

std::vector<ReductionOptions> ParseReductions(const std::string& list) {
  std::vector<ReductionOptions> out;
  for (const std::string& item : CommaItems(list)) out.push_back(ParseReduction(item));
  if (out.empty()) throw UsageError("--reductions is empty");
  return out;
}

std::vector<SolverMethod> ParseMethods(const std::string& list) {
  std::vector<SolverMethod> out;
  for (const std::string& item : CommaItems(list)) {
    out.push_back(ParseChoice("--methods", item, SolverMethod::kLm));
  }
  if (out.empty()) throw UsageError("--methods is empty");
  return out;
}

std::string Cell(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

void PrintTable(const BenchmarkReport& report) {
  std::printf("%-8s %-7s %8s %5s %9s %11s %9s %9s %8s %8s %9s %9s\n", "factor", "method", "points",
              "conv", "median_s", "evaluations", "DEV_full", "DEV_max", "sT_SZ", "sT_BR", "sR_SZ",
              "sR_BR");
  for (const BenchmarkSummary& s : report.summaries) {
    const std::string factor =
        std::to_string(s.reduction.dN) + "x" + std::to_string(s.reduction.dM);
    const std::string conv = std::to_string(s.converged) + "/" + std::to_string(s.runs);
    std::printf(
        "%-8s %-7s %8zu %5s %9s %11s %9s %9s %8s %8s %9s %9s\n", factor.c_str(), ToString(s.method),
        s.points_used, conv.c_str(), Cell(s.median_seconds, "%.3f").c_str(),
        Cell(s.median_evaluations, "%.0f").c_str(), Cell(s.median_dev_full_mm, "%.5f").c_str(),
        Cell(s.max_dev_full_mm, "%.5f").c_str(), Cell(s.hand_eye.translation_mm, "%.4f").c_str(),
        Cell(s.plate.translation_mm, "%.4f").c_str(), Cell(s.hand_eye.rotation_deg, "%.5f").c_str(),
        Cell(s.plate.rotation_deg, "%.5f").c_str());
  }
  std::printf(
      "(DEV_full: median and largest DEV over every point of the data, mm; sT, sR: spread\n"
      " of the S-Z and B-R translations [mm] and rotations [deg] over the converged runs)\n");
  for (const ReductionOptions& r : report.options.reductions) {
    const BenchmarkSummary* lm = FindSummary(report, SolverMethod::kLm, r);
    const BenchmarkSummary* pw = FindSummary(report, SolverMethod::kPowell, r);
    if (!lm || !pw) continue;
    std::printf(
        "%dx%d: Powell/LM median wall time %.1f (%.3f s / %.3f s), evaluations %.0f / %.0f\n", r.dN,
        r.dM, pw->median_seconds / lm->median_seconds, pw->median_seconds, lm->median_seconds,
        pw->median_evaluations, lm->median_evaluations);
  }
}

}  // namespace

int RunBench(int argc, char** argv) {
  Args args(
      "bench",
      "Powell (the paper's method) against Levenberg-Marquardt on one scans file, the paper's\n"
      "Figure 10 for both: for every reduction factor and repetition, both methods calibrate\n"
      "from the same randomized hand-eye start. Prints a table, writes the runs and summaries\n"
      "as JSON and a plot as SVG; one progress line per run on stderr. Figures are printed,\n"
      "never asserted: machines are shared and noisy. --single times one calibration instead.\n"
      "--basin (needs --truth) calibrates from --starts seeded starts around the truth, the\n"
      "hand-eye and plate poses +-30 deg / +-50 mm off unless the spreads are given, and counts\n"
      "those that reach it; exit 1 if one converged elsewhere.",
      {{"scans", "FILE", "scans (lpcal-scans/1)", ""},
       {"config", "FILE", "configuration (lpcal-config/1)", ""},
       {"truth", "FILE", "true parameters (simulations): errors in the JSON", ""},
       {"out", "FILE", "benchmark report (lpcal-bench/1 JSON; not with --single, --basin)",
        "bench.json"},
       {"plot", "FILE", "Figure-10 style plot (SVG); default: --out with .svg", ""},
       {"reductions", "LIST", "reduction factors dNxdM, comma-separated",
        "8x8,16x8,32x16,64x32,128x64"},
       {"repetitions", "N", "randomized starts per factor", "8"},
       {"methods", "LIST", "lm, powell or both", "lm,powell"},
       {"seed", "N", "seed of the randomized starts", "1"},
       {"rotation-spread", "DEG", "hand-eye rotations start within +-DEG (--basin: 30)", "5"},
       {"translation-spread", "MM", "hand-eye translations start within +-MM (--basin: 50)", "7.5"},
       {"threads", "N", "threads (0: all cores)", "0"},
       {"quick", "", "smoke run: 16x8,32x16,64x32, 2 repetitions (about a minute)", ""},
       {"single", "", "time one calibration of the configuration (method, memory)", ""},
       {"basin", "", "the basin of convergence: far starts around --truth", ""},
       {"starts", "N", "--basin: starts", "20"},
       {"within", "STD", "--basin: a start reached the truth with every parameter within STD std",
        "3"},
       {"poses", "LIST", "--basin: the poses to offset, hand-eye and/or plate", "hand-eye,plate"},
       {"no-dev-log", "", "--single: skip the exact DEV in the per-iteration log", ""}});
  if (!args.Parse(argc, argv)) return 0;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  BenchmarkOptions bench;
  const bool single = args.Flag("single");
  const bool basin = args.Flag("basin");
  if (single && basin) throw UsageError("--single and --basin exclude each other");
  // They print their tables and write no file: a report asked of them is refused, not
  // silently left unwritten.
  if ((single || basin) && (args.Has("out") || args.Has("plot"))) {
    throw UsageError(std::string("--out and --plot are the Figure-10 benchmark's files; --") +
                     (single ? "single" : "basin") +
                     " prints its table on stdout and writes none (redirect it)");
  }
  BasinOptions basin_options;
  if (basin) {
    if (!args.Has("truth")) throw UsageError("--basin needs --truth (the simulation's truth.json)");
    basin_options = ParseBasin(args);
  }
  std::string out_path, plot_path;
  if (!single && !basin) {
    bench.reductions = ParseReductions(args.Get("reductions"));
    bench.repetitions = args.GetInt("repetitions");
    bench.methods = ParseMethods(args.Get("methods"));
    bench.seed = args.GetInt("seed");
    bench.rotation_spread_deg = args.GetDouble("rotation-spread");
    bench.translation_spread_mm = args.GetDouble("translation-spread");
    if (args.Flag("quick")) {
      if (!args.Has("reductions")) bench.reductions = {{16, 8}, {32, 16}, {64, 32}};
      if (!args.Has("repetitions")) bench.repetitions = 2;
    }
    const std::string bench_error = bench.Check();
    if (!bench_error.empty()) throw UsageError(bench_error);
    out_path = args.Get("out");
    plot_path = args.Has("plot") ? args.Get("plot") : out_path;
    if (!args.Has("plot")) {
      const size_t dot = plot_path.rfind('.');
      const size_t slash = plot_path.rfind('/');
      if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
        plot_path.resize(dot);
      plot_path += ".svg";
    }
    if (out_path == plot_path) throw UsageError("--out and --plot must differ");
  }
  CommandInputs in = ReadCommandInputs(args, {out_path, plot_path});
  if (args.Flag("no-dev-log")) in.options.lm.dev_every_iteration = false;
  const CalibrationOptions& options = in.options;
  const ScanSet& scans = in.scans;
  const double read_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (single) return RunSingle(scans, options, read_s, PeakRssMiB());
  if (basin) return RunBasin(scans, options, *in.Truth(), basin_options);

  std::fprintf(stderr, "%zu scans, %zu points; %zu factors x %d repetitions x %zu methods\n",
               scans.scans.size(), scans.NumPoints(), bench.reductions.size(), bench.repetitions,
               bench.methods.size());
  const BenchmarkReport report = RunMethodBenchmark(
      scans, options, in.Truth(), bench, [](const BenchmarkRun& r, int done, int total) {
        std::fprintf(stderr,
                     "[%d/%d] %dx%d %-6s start %d: %.3f s, %ld evaluations, DEV %.5f mm (all "
                     "points %.5f mm), %s (kept: %s)\n",
                     done, total, r.reduction.dN, r.reduction.dM, ToString(r.method),
                     r.repetition + 1, r.seconds, r.evaluations, r.dev_mm, r.dev_full_mm,
                     r.converged ? "converged" : "NOT converged", r.kept_attempt.c_str());
      });
  PrintTable(report);
  WriteBenchmarkFiles(report, in.scans_path, in.config_path, CommandLine("bench", argc, argv),
                      out_path, plot_path);
  std::printf("wrote %s and %s (%.0f s in all)\n", out_path.c_str(), plot_path.c_str(),
              report.seconds_total);
  return 0;
}

}  // namespace lpcal
