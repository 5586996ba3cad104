#include <cstdio>
#include <string>
#include <vector>

#include "io/input_error.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "solver/calibrate.h"
#include "solver/pose_readings.h"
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
       {"quiet", "", "no per-iteration progress", ""},
       {"no-pose-check", "",
        "when the fit fails, do not check whether the poses fit another pose_convention", ""}});
  if (!args.Parse(argc, argv)) return 0;
  for (const char* flag : {"scans", "config"}) args.Required(flag);  // named in this order
  const std::string out_path = args.Required("out");
  const std::string report_path = args.Has("report") ? args.Get("report") : "";
  const std::string ply_path = args.Has("ply") ? args.Get("ply") : "";
  for (const std::string& extra : {report_path, ply_path}) {
    if (!extra.empty() && extra == out_path)
      throw UsageError("--report and --ply must differ from --out");
  }
  InputFlags flags;
  flags.hash_scans = true;  // the result's provenance
  const CommandInputs in = ReadCommandInputs(args, {out_path, report_path, ply_path}, flags);
  const CalibrationOptions& options = in.options;
  const Provenance prov = ProvenanceOf(in, "calibrate", argc, argv);

  const bool quiet = args.Flag("quiet");
  const InterruptGuard interrupt;  // Ctrl-C: stop the solve cleanly, write nothing
  const CalibrationResult result = Calibrate(
      in.scans, options,
      [&](const IterationRecord& r) {
        if (!quiet) PrintProgress(r);
      },
      interrupt.flag());
  if (result.cancelled) return ReportInterrupted("calibrate", out_path);
  if (!result.converged && !result.refused && !args.Flag("no-pose-check")) {
    // A failed fit may be a mislabelled pose convention (solver/pose_readings.h): refuse
    // with the likely one rather than write a result from poses read wrongly.
    const std::vector<PoseReading> others = OtherPoseReadings(in.scans);
    if (!others.empty()) {
      std::fprintf(stderr,
                   "the fit failed: checking whether the poses fit another convention (%zu "
                   "readings)\n",
                   others.size());
      const PoseConventionVerdict verdict = JudgePoseReadings(in.scans, others, options);
      if (!verdict.message.empty()) {
        throw InputError(in.scans_path, "pose_convention", verdict.message);
      }
    }
  }
  WriteResultFile(result, options, prov, out_path);

  PrintParameterTable(stdout, result, in.Truth());
  PoseConvention convention = PoseConvention::kXyzFixedDeg;
  FromString(in.scans.pose_convention, &convention);  // the reader wrote a known name
  PrintRobotFrames(stdout, RobotFramesOf(result.values, result.covariance, convention));
  std::printf(
      "\nDEV %.5f mm (initial %.5f mm) over %zu accepted points, %zu rejected (gate %.3f mm)\n",
      result.dev_mm, result.dev_initial_mm, result.points_accepted, result.points_rejected,
      result.gate_mm);
  std::printf("%d iterations in %zu stages, %.1f s\n", result.iterations, result.stages.size(),
              result.seconds_total);
  std::printf("start: hand-eye %s, plate %s\n", ToString(result.hand_eye_start),
              ToString(result.plate_start));
  if (result.auto_start && (result.auto_start_fallback || result.auto_start->failure.empty())) {
    std::printf("%s%s\n", result.auto_start_fallback ? "the fit failed from the given start: " : "",
                result.auto_start->Describe().c_str());
  }
  if (result.auto_start && result.auto_start->failure.empty()) {
    const ParamVector& v = result.auto_start->values;
    if (result.auto_start->hand_eye) {
      std::printf("  found hand-eye  X_SZ..RZ_SZ  %.2f %.2f %.2f mm  %.2f %.2f %.2f deg\n", v[kXSZ],
                  v[kYSZ], v[kZSZ], v[kRXSZ], v[kRYSZ], v[kRZSZ]);
    }
    if (result.auto_start->plate) {
      std::printf("  found plate     X_BR..RZ_BR  %.2f %.2f %.2f mm  %.2f %.2f %.2f deg\n", v[kXBR],
                  v[kYBR], v[kZBR], v[kRXBR], v[kRYBR], v[kRZBR]);
    }
  }
  for (const ShiftSearchRecord& s : result.shift_searches) {
    if (s.applied) {
      std::printf(
          "after stage %d the plate fitted better %d, %d pitches over (X_R, Y_R): moved it "
          "(score, the share-equivalent of points beyond max_dz: %.4f -> %.4f) and ran the stage "
          "again\n",
          s.stage + 1, s.shift_x, s.shift_y, s.score_current, s.score_best);
    }
  }
  for (const AttemptRecord& a : result.attempts) {
    std::printf("start tried: %s: %s, DEV %.5f mm, score %.4f%s\n", a.plan.c_str(),
                a.converged ? "converged" : "not converged", a.dev_mm, a.score,
                a.kept ? " (kept)" : "");
  }
  if (result.plate_quarter_turns != 0) {
    std::printf(
        "plate: of %d twins that fit exactly as well (turns of the plate about Z_R), kept the "
        "one %d deg from the fit's, %.1f deg from the initial plate rotation; no other "
        "parameter changes\n",
        result.plate_exact_twins, 90 * result.plate_quarter_turns, result.plate_twin_distance_deg);
  }
  for (const std::string& w : result.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("%s; wrote %s\n", result.converged ? "converged" : "NOT CONVERGED", out_path.c_str());
  if (!report_path.empty() || !ply_path.empty()) {
    WriteCalibrationReport(RecordOfResult(result, options, prov, out_path), in.scans, in.Truth(),
                           out_path, in.scans_path, report_path, ply_path);
  }
  return result.converged ? 0 : 1;
}

}  // namespace lpcal
