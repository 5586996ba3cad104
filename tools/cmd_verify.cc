#include <cmath>
#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/input_error.h"
#include "io/result_io.h"
#include "io/sha256.h"
#include "io/verify_html.h"
#include "io/verify_io.h"
#include "solver/verify.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunVerify(int argc, char** argv) {
  Args args("verify",
            "Says whether a finished calibration still holds, from new scans of the plate: the\n"
            "plate located with the calibration, then the scans' residuals judged against what\n"
            "the detection noise, the stated robot accuracy and the calibration's own uncertainty\n"
            "allow (and, with --plate-unmoved, the located plate against the calibration's), at a\n"
            "stated false-alarm rate (solver/verify.h); and how far the new scans pull the\n"
            "calibration's parameters, to say what most likely moved. Exit 0: it holds; 1: it no\n"
            "longer does; 2: bad input. Writes lpcal-verify/1 (docs/formats.md).",
            {{"scans", "FILE", "new scans of the plate (lpcal-scans/1)", ""},
             {"calibration", "FILE", "the calibration (lpcal-result/1)", ""},
             {"config", "FILE", "the settings (default: the calibration's)", ""},
             {"out", "FILE", "the decision (lpcal-verify/1)", ""},
             {"plate-unmoved", "",
              "the plate has not moved since the calibration: test its located pose too", ""},
             {"report", "FILE", "also the verify page (.html, io/verify_html.h)", ""},
             {"false-alarm", "P", "the chance of failing a calibration that still holds", "0.01"},
             {"threads", "N", "threads (0: all cores; overrides the configuration)", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string calib_path = args.Required("calibration");
  const std::string out_path = args.Required("out");
  RefuseOverwrite(out_path, calib_path);
  const std::string report_path = args.Has("report") ? args.Get("report") : "";
  if (!report_path.empty()) RefuseOverwrite(report_path, calib_path);
  InputFlags flags;
  flags.require_free = false;
  flags.check_data = false;
  flags.default_config = calib_path;
  CommandInputs in = ReadCommandInputs(args, {out_path, report_path}, flags);
  const ResultRecord calibration = ReadResultFile(calib_path);
  if (!calibration.uncertainty.computed) {
    std::fprintf(stderr,
                 "lpcal verify: note: %s holds no uncertainty; the calibration's own error is "
                 "not counted\n",
                 calib_path.c_str());
  }
  CalibrationOptions& options = in.options;
  options.values = calibration.configuration.values;  // the calibration's final values
  options.hand_eye_start = options.plate_start = StartSource::kGiven;
  VerifyOptions vo;
  vo.plate_unmoved = args.Flag("plate-unmoved");
  vo.false_alarm = args.GetDouble("false-alarm");
  if (const std::string e = vo.Check(); !e.empty()) throw UsageError("--false-alarm: " + e);
  const InterruptGuard interrupt;
  const VerifyResult v =
      VerifyCalibration(in.scans, options, ReadCalibrationCovariance(calib_path, true),
                        calibration.uncertainty.detection_std_px, vo, interrupt.flag());
  if (interrupt.flag()->load()) return ReportInterrupted("verify", out_path);
  if (!v.computed) {
    throw InputError(
        in.scans_path, "",
        "no decision: " + (v.warnings.empty() ? std::string("the locate failed") : v.warnings[0]));
  }
  VerifyRecord record = RecordOfVerify(v, calibration.dev_mm);
  record.calibration_path = calib_path;
  record.calibration_sha256 = Sha256OfFile(calib_path);
  record.scans_path = in.scans_path;
  WriteVerifyFile(record, out_path);
  if (!report_path.empty()) WriteVerifyHtml(record, report_path);

  std::printf("%-16s %8s %12s %12s %10s  %s\n", "scan", "points", "RMS (um)", "expected", "mean",
              "");
  for (const ScanCheck& c : v.scans) {
    const double n = static_cast<double>(std::max<size_t>(1, c.points));
    std::printf("%-16s %8zu %12.2f %12.2f %10.2f  %s\n", c.id.c_str(), c.points,
                1000.0 * std::sqrt(c.statistic_mm2 / n), 1000.0 * std::sqrt(c.expected_mm2 / n),
                1000.0 * c.mean_mm, c.disagrees ? "disagrees" : "");
  }
  std::printf(
      "\nDEV %.5f mm on these scans (the calibration's %.5f mm); detection noise %.3g px "
      "(%s)\n",
      v.located.fit.dev_mm, calibration.dev_mm, v.sigma_v_px,
      v.sigma_v_measured ? "measured on these scans" : "the calibration's");
  for (const std::string& r : v.reasons) std::printf("- %s\n", r.c_str());
  for (const std::string& w : v.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("%s (false-alarm rate %.3g); wrote %s%s%s\n",
              v.holds ? "HOLDS: the calibration still fits this cell"
                      : "DOES NOT HOLD: recalibrate (the reasons above)",
              vo.false_alarm, out_path.c_str(), report_path.empty() ? "" : " and ",
              report_path.c_str());
  return v.holds ? 0 : 1;
}

}  // namespace lpcal
