#include <cmath>
#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "io/sha256.h"
#include "solver/locate.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunLocate(int argc, char** argv) {
  Args args("locate",
            "Locates a plate with a finished calibration (the paper's section 5.3): the\n"
            "intrinsics and the hand-eye pose held at the calibration's values, only the\n"
            "plate's pose fitted, with its uncertainty (the fit's and the calibration's own,\n"
            "carried over). Also the periodic check that a cell is still calibrated: the DEV\n"
            "on the plate against DEV_max.",
            {{"scans", "FILE", "scans of the plate (lpcal-scans/1)", ""},
             {"calibration", "FILE", "the calibration (lpcal-result/1)", ""},
             {"config", "FILE",
              "the plate's initial pose and the settings (default: the calibration's)", ""},
             {"out", "FILE", "result (lpcal-result/1, with a \"locate\" section)", ""},
             {"truth", "FILE", "the plate's true pose, to print the errors (simulations)", ""},
             {"threads", "N", "threads (0: all cores; overrides the configuration)", ""},
             {"quiet", "", "no per-iteration progress", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string calib_path = args.Required("calibration");
  const std::string out_path = args.Required("out");
  RefuseOverwrite(out_path, calib_path);
  InputFlags flags;
  flags.require_free = false;
  flags.check_data = false;
  flags.default_config = calib_path;
  flags.hash_scans = true;  // the located file's provenance
  CommandInputs in = ReadCommandInputs(args, {out_path}, flags);
  CalibrationOptions& options = in.options;
  const ParamVector calibrated = ReadParameterValues(calib_path);
  for (int i = 0; i < kPlateOffset; ++i) options.values[i] = calibrated[i];
  const ParameterCovariance cal_cov = ReadCalibrationCovariance(calib_path);
  const Provenance prov = ProvenanceOf(in, "locate", argc, argv);

  const bool quiet = args.Flag("quiet");
  const InterruptGuard interrupt;
  const LocateResult r = LocatePlate(
      in.scans, options, cal_cov.params.empty() ? nullptr : &cal_cov,
      [&](const IterationRecord& it) {
        if (!quiet) PrintProgress(it);
      },
      interrupt.flag());
  if (r.fit.cancelled) return ReportInterrupted("locate", out_path);
  WriteLocateFile(r, options, prov, {calib_path, Sha256OfFile(calib_path)}, out_path);

  std::printf("%-6s %-4s %14s %14s %10s %10s %10s", "param", "unit", "initial", "located",
              "std fit", "std calib", "std");
  if (in.truth) std::printf(" %14s %10s %7s", "truth", "error", "err/std");
  std::printf("\n");
  for (int k = 0; k < kPoseSize; ++k) {
    const int i = kPlateOffset + k;
    std::printf("%-6s %-4s %14.6f %14.6f %10.4g %10.4g %10.4g", ParamName(i), ParamTable()[i].unit,
                r.fit.initial[i], r.fit.values[i], std::sqrt(r.fit_covariance(k, k)),
                std::sqrt(r.calibration_covariance(k, k)), r.Std(k));
    if (in.truth) {
      const double e = r.fit.values[i] - (*in.truth)[i];
      std::printf(" %14.6f %10.4g %7.2f", (*in.truth)[i], e, std::abs(e) / r.Std(k));
    }
    std::printf("\n");
  }
  if (!r.has_calibration_covariance) {
    std::printf(
        "note: %s holds no covariance; the std is the fit's alone, without the calibration's "
        "own uncertainty\n",
        calib_path.c_str());
  }
  std::printf("\nDEV %.5f mm on this plate over %zu points (DEV_max %.3f mm)\n", r.fit.dev_mm,
              r.fit.points_accepted, options.dev_max_mm);
  for (const std::string& w : r.fit.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("%s; wrote %s\n",
              r.fit.converged ? "located: the calibration fits this plate"
                              : "NOT LOCATED within DEV_max: check the cell (recalibrate?)",
              out_path.c_str());
  return r.fit.converged ? 0 : 1;
}

}  // namespace lpcal
