#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/scans_io.h"
#include "solver/calibrate.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

namespace {
double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}
}  // namespace

int RunBench(int argc, char** argv) {
  Args args("bench",
            "Times one calibration of a scans file and prints wall time, CPU time and peak\n"
            "memory (figures are printed, never asserted: machines are shared and noisy).",
            {{"scans", "FILE", "scans (lpcal-scans/1)", ""},
             {"config", "FILE", "configuration (lpcal-config/1)", ""},
             {"threads", "N", "threads (0: all cores)", "0"},
             {"no-dev-log", "", "skip the exact DEV in the per-iteration log", ""}});
  if (!args.Parse(argc, argv)) return 0;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  CalibrationOptions options = ReadConfig(args.Required("config"));
  options.lm.threads = args.GetInt("threads");
  if (args.Flag("no-dev-log")) options.lm.dev_every_iteration = false;
  const std::string error = options.Check();
  if (!error.empty()) throw UsageError(error);
  const ScanSet scans = ReadScans(args.Required("scans"));
  const double read_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double rss_after_read = PeakRssMiB();
  const CalibrationResult r = Calibrate(scans, options);
  const double total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const double cpu_s =
      u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  std::printf("points            %zu (used %zu)\n", r.points_in_data, r.points_used);
  std::printf("read scans        %.2f s (peak RSS after reading %.0f MiB)\n", read_s,
              rss_after_read);
  std::printf(
      "calibrate         %.2f s (setup %.2f s, solve %.2f s), %d iterations in %zu stages\n",
      r.seconds_total, r.seconds_setup, r.seconds_solve, r.iterations, r.stages.size());
  std::printf("wall time total   %.2f s, CPU time %.2f s, threads %d\n", total_s, cpu_s,
              options.lm.threads);
  std::printf("peak memory       %.0f MiB (max RSS)\n", PeakRssMiB());
  std::printf("DEV               %.5f mm, %s\n", r.dev_mm,
              r.converged ? "converged" : "NOT converged");
  return r.converged ? 0 : 1;
}

}  // namespace lpcal
