#include <cmath>
#include <cstdio>
#include <string>

#include "io/input_error.h"
#include "io/plan_io.h"
#include "solver/plan.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunPlan(int argc, char** argv) {
  Args args(
      "plan",
      "Predicts, before any scan is taken, the uncertainty that a calibration from a set\n"
      "of robot poses will have: the plate ray-traced from the configuration's nominal\n"
      "cell (its hand-eye, plate pose and intrinsics) at the poses of --scans (their\n"
      "detections are not used), then the calibration's own covariance with the stated\n"
      "detection noise and robot accuracy (uncertainty.u_robot_mm ...). Writes\n"
      "lpcal-plan/1 (docs/formats.md).",
      {{"scans", "FILE", "the robot poses: a scans file (lpcal-scans/1)", ""},
       {"config", "FILE", "the nominal cell and the settings (lpcal-config/1 or a result)", ""},
       {"out", "FILE", "the plan (lpcal-plan/1)", ""},
       {"sigma-v", "PX",
        "the detection noise on v (std; default: the configuration's uncertainty.u_v_px, "
        "or 0.1 px, the paper's simulation, where that is from the data)",
        ""},
       {"threads", "N", "threads (0: all cores; overrides the configuration)", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string out_path = args.Required("out");
  InputFlags flags;
  flags.require_free = true;
  flags.check_data = false;  // the detections are not used
  CommandInputs in = ReadCommandInputs(args, {out_path}, flags);
  const std::string refusal = PlanRefusal(in.scans, in.options);
  if (!refusal.empty()) throw UsageError(refusal);
  double sigma_v = in.options.uncertainty.u_v_px >= 0.0 ? in.options.uncertainty.u_v_px : 0.1;
  if (args.Has("sigma-v")) sigma_v = args.GetDouble("sigma-v");
  if (!(sigma_v > 0.0 && sigma_v < 100.0)) {
    throw UsageError("--sigma-v must be a positive number of pixels (below 100)");
  }
  const PlanPrediction p = PredictPlan(in.scans, in.options, sigma_v);
  if (!p.computed) {
    for (const std::string& w : p.warnings) std::fprintf(stderr, "lpcal plan: %s\n", w.c_str());
    throw InputError(in.scans_path, "", "no prediction from these poses");
  }
  const PlanRecord record = RecordOfPlan(in.scans, p, in.options);
  WritePlanFile(record, out_path);
  std::printf(
      "predicted from %zu scans, %zu points (detection noise %.3g px; robot %.3g mm, "
      "%.3g deg per scan, jitter %.3g mm)\n",
      in.scans.scans.size(), p.points, sigma_v, record.u_robot_mm, record.u_robot_deg,
      record.u_jitter_mm);
  std::printf("%-7s %-4s %12s %12s %12s\n", "param", "unit", "std", "std robot", "std indep.");
  for (int i = 0; i < kNumParams; ++i) {
    if (!in.options.optimize[i]) continue;
    std::printf("%-7s %-4s %12.4g %12.4g %12.4g\n", ParamName(i), ParamTable()[i].unit,
                record.predicted_std[i], record.predicted_std_robot[i],
                record.predicted_std_independent[i]);
  }
  std::printf("\nexpected DEV %.4f mm (at the true parameters; a fit comes out a little lower)\n",
              p.expected_dev_mm);
  for (const std::string& w : p.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

}  // namespace lpcal
