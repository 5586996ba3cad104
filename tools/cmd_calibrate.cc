#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "io/sha256.h"
#include "solver/calibrate.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunCalibrate(int argc, char** argv) {
  Args args(
      "calibrate",
      "Finds the profilometer's intrinsics, the hand-eye pose and the plate's pose from\n"
      "scans of the reference plate (Levenberg-Marquardt on every detected point, or the\n"
      "paper's Powell method with --solver powell).\n"
      "Prints initial, final (and true) values; progress per iteration on stderr.",
      {{"scans", "FILE", "scans (lpcal-scans/1)", ""},
       {"config", "FILE", "configuration (lpcal-config/1) or an earlier result", ""},
       {"out", "FILE", "result (lpcal-result/1)", ""},
       {"truth", "FILE", "true parameters to print beside the result (simulations)", ""},
       {"threads", "N", "threads (0: all cores; overrides the configuration)", ""},
       {"reduction", "NxM", "point-cloud reduction dN x dM (overrides the configuration)", ""},
       {"solver", "NAME", "lm or powell (the paper's method; overrides the configuration)", ""},
       {"report", "FILE", "also the calibration report (HTML, as lpcal report)", ""},
       {"ply", "FILE", "also the cloud in the plate frame coloured by deviation (.ply)", ""},
       {"quiet", "", "no per-iteration progress", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string scans_path = args.Required("scans");
  const std::string config_path = args.Required("config");
  const std::string out_path = args.Required("out");
  RefuseOverwrite(out_path, scans_path);
  RefuseOverwrite(out_path, config_path);
  if (args.Has("truth")) RefuseOverwrite(out_path, args.Get("truth"));
  const std::string report_path = args.Has("report") ? args.Get("report") : "";
  const std::string ply_path = args.Has("ply") ? args.Get("ply") : "";
  for (const std::string& extra : {report_path, ply_path}) {
    if (extra.empty()) continue;
    if (extra == out_path) throw UsageError("--report and --ply must differ from --out");
    RefuseOverwrite(extra, scans_path);
    RefuseOverwrite(extra, config_path);
  }

  CalibrationOptions options = ReadConfig(config_path);
  if (args.Has("threads")) options.lm.threads = args.GetInt("threads");
  if (args.Has("reduction")) options.reduction = ParseReduction(args.Get("reduction"));
  if (args.Has("solver")) options.method = args.Get("solver");
  const std::string error = options.Check();
  if (!error.empty()) throw UsageError(error);
  ParamVector truth{};
  const bool has_truth = args.Has("truth");
  if (has_truth) truth = ReadParameterValues(args.Get("truth"));
  const ScanSet scans = ReadScans(scans_path);
  CheckCalibrationInputs(scans, options, scans_path, config_path);
  const Provenance prov{scans_path, config_path, CommandLine("calibrate", argc, argv),
                        Sha256OfFile(scans_path), Sha256OfFile(config_path)};
  std::fprintf(stderr, "%zu scans, %zu profiles, %zu points\n", scans.scans.size(),
               scans.NumProfiles(), scans.NumPoints());

  const bool quiet = args.Flag("quiet");
  const InterruptGuard interrupt;  // Ctrl-C: stop the solve cleanly, write nothing
  const CalibrationResult result = Calibrate(
      scans, options,
      [&](const IterationRecord& r) {
        if (!quiet) PrintProgress(r);
      },
      interrupt.flag());
  if (result.cancelled) {
    std::fprintf(stderr, "lpcal calibrate: interrupted; nothing written (%s is unchanged)\n",
                 out_path.c_str());
    return kExitInterrupted;
  }
  const nlohmann::ordered_json result_json = ResultToJson(result, options, prov);
  WriteJsonFile(result_json, out_path);

  PrintParameterTable(stdout, result, has_truth ? &truth : nullptr);
  std::printf(
      "\nDEV %.5f mm (initial %.5f mm) over %zu accepted points, %zu rejected (gate %.3f mm)\n",
      result.dev_mm, result.dev_initial_mm, result.points_accepted, result.points_rejected,
      result.gate_mm);
  std::printf("%d iterations in %zu stages, %.1f s\n", result.iterations, result.stages.size(),
              result.seconds_total);
  for (const std::string& w : result.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("%s; wrote %s\n", result.converged ? "converged" : "NOT CONVERGED", out_path.c_str());
  if (!report_path.empty() || !ply_path.empty()) {
    WriteCalibrationReport(result_json, scans, result.values, options.plate,
                           has_truth ? &truth : nullptr, out_path, scans_path, report_path,
                           ply_path);
  }
  return result.converged ? 0 : 1;
}

}  // namespace lpcal
