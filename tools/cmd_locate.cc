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
  const std::string scans_path = args.Required("scans");
  const std::string calib_path = args.Required("calibration");
  const std::string out_path = args.Required("out");
  const std::string config_path = args.Has("config") ? args.Get("config") : calib_path;
  RefuseOverwrite(out_path, scans_path);
  RefuseOverwrite(out_path, calib_path);
  RefuseOverwrite(out_path, config_path);
  if (args.Has("truth")) RefuseOverwrite(out_path, args.Get("truth"));

  CalibrationOptions options =
      ParseConfig(ReadJsonFile(config_path), config_path, /*require_free=*/false);
  const ParamVector calibrated = ReadParameterValues(calib_path);
  for (int i = 0; i < kPlateOffset; ++i) options.values[i] = calibrated[i];
  if (args.Has("threads")) options.lm.threads = args.GetInt("threads");
  const ParameterCovariance cal_cov = ReadCalibrationCovariance(calib_path);
  ParamVector truth{};
  const bool has_truth = args.Has("truth");
  if (has_truth) truth = ReadParameterValues(args.Get("truth"));
  const ScanSet scans = ReadScans(scans_path);
  const Provenance prov{scans_path, config_path, CommandLine("locate", argc, argv),
                        Sha256OfFile(scans_path), Sha256OfFile(config_path)};
  std::fprintf(stderr, "%zu scans, %zu profiles, %zu points\n", scans.scans.size(),
               scans.NumProfiles(), scans.NumPoints());

  const bool quiet = args.Flag("quiet");
  const InterruptGuard interrupt;
  const LocateResult r = LocatePlate(
      scans, options, cal_cov.params.empty() ? nullptr : &cal_cov,
      [&](const IterationRecord& it) {
        if (!quiet) PrintProgress(it);
      },
      interrupt.flag());
  if (r.fit.cancelled) {
    std::fprintf(stderr, "lpcal locate: interrupted; nothing written (%s is unchanged)\n",
                 out_path.c_str());
    return kExitInterrupted;
  }
  CalibrationOptions recorded = options;
  recorded.optimize = r.fit.optimized;
  nlohmann::ordered_json j = ResultToJson(r.fit, recorded, prov);
  nlohmann::ordered_json std_fit = nlohmann::ordered_json::object(), std_cal = std_fit,
                         std_total = std_fit;
  for (int k = 0; k < kPoseSize; ++k) {
    const char* name = ParamName(kPlateOffset + k);
    std_fit[name] = NumberOrNull(std::sqrt(r.fit_covariance(k, k)));
    std_cal[name] = NumberOrNull(std::sqrt(r.calibration_covariance(k, k)));
    std_total[name] = NumberOrNull(r.Std(k));
    j["parameters"][name]["std"] = NumberOrNull(r.Std(k));
  }
  nlohmann::ordered_json cov = nlohmann::ordered_json::array();
  for (int a = 0; a < kPoseSize; ++a) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int b = 0; b < kPoseSize; ++b) row.push_back(NumberOrNull(r.covariance(a, b)));
    cov.push_back(row);
  }
  j["locate"] = {{"calibration", calib_path},
                 {"calibration_sha256", Sha256OfFile(calib_path)},
                 {"calibration_covariance_used", r.has_calibration_covariance},
                 {"std_fit", std_fit},
                 {"std_calibration", std_cal},
                 {"std", std_total},
                 {"covariance", cov}};
  WriteJsonFile(j, out_path);

  std::printf("%-6s %-4s %14s %14s %10s %10s %10s", "param", "unit", "initial", "located",
              "std fit", "std calib", "std");
  if (has_truth) std::printf(" %14s %10s %7s", "truth", "error", "err/std");
  std::printf("\n");
  for (int k = 0; k < kPoseSize; ++k) {
    const int i = kPlateOffset + k;
    std::printf("%-6s %-4s %14.6f %14.6f %10.4g %10.4g %10.4g", ParamName(i), ParamTable()[i].unit,
                r.fit.initial[i], r.fit.values[i], std::sqrt(r.fit_covariance(k, k)),
                std::sqrt(r.calibration_covariance(k, k)), r.Std(k));
    if (has_truth) {
      const double e = r.fit.values[i] - truth[i];
      std::printf(" %14.6f %10.4g %7.2f", truth[i], e, std::abs(e) / r.Std(k));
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
