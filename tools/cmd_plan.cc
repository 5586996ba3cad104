#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "io/config_io.h"
#include "io/input_error.h"
#include "io/json_file.h"
#include "io/plan_io.h"
#include "io/pose_convention.h"
#include "solver/plan.h"
#include "solver/plan_proposal.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

namespace {

// --image W,H: the camera's image size in pixels.
std::pair<int, int> ImageSize(const Args& args) {
  const std::vector<double> image = ParseNumberList(args.Get("image"), "--image");
  if (image.size() != 2 || !(image[0] >= 2 && image[0] <= 100000) ||
      !(image[1] >= 2 && image[1] <= 100000)) {
    throw UsageError("--image needs the image's width and height in pixels: W,H");
  }
  return {static_cast<int>(image[0]), static_cast<int>(image[1])};
}

// --config read on its own (no scans file to read with it), --threads applied.
CalibrationOptions ReadNominalCell(const Args& args, const std::string& out_path) {
  const std::string config_path = args.Required("config");
  RefuseOverwrite(out_path, config_path);
  CalibrationOptions options = ParseConfig(ReadJsonFile(config_path), config_path, true);
  if (args.Has("threads")) options.lm.threads = args.GetInt("threads");
  return options;
}

// The detection noise a plan states: --sigma-v, else the configuration's u_v_px, else 0.1 px.
double StatedSigmaV(const Args& args, const CalibrationOptions& options) {
  double sigma_v = options.uncertainty.u_v_px >= 0.0 ? options.uncertainty.u_v_px : 0.1;
  if (args.Has("sigma-v")) sigma_v = args.GetDouble("sigma-v");
  if (!(sigma_v > 0.0 && sigma_v < 100.0)) {
    throw UsageError("--sigma-v must be a positive number of pixels (below 100)");
  }
  return sigma_v;
}

int ProposeAPlan(const Args& args, const std::string& out_path) {
  if (args.Has("scans")) throw UsageError("--propose takes no --scans (it proposes the poses)");
  const std::string config_path = args.Required("config");
  const CalibrationOptions options = ReadNominalCell(args, out_path);
  ProposalOptions po;
  po.scans = args.GetInt("propose");
  po.profiles = args.GetInt("profiles");
  const std::vector<double> standoff = ParseNumberList(args.Get("standoff"), "--standoff");
  if (standoff.size() != 2) throw UsageError("--standoff needs two numbers: MIN,MAX (mm)");
  po.standoff_min_mm = standoff[0];
  po.standoff_max_mm = standoff[1];
  po.tilt_max_deg = args.GetDouble("tilt-max");
  po.max_ratio = args.GetDouble("max-ratio");
  po.sigma_v_px = StatedSigmaV(args, options);
  const std::pair<int, int> image = ImageSize(args);
  po.width = image.first;
  po.height = image.second;
  if (const std::string e = po.Check(); !e.empty()) throw UsageError(e);
  const PoseConvention convention =
      ParseChoice("--pose-convention", args.Get("pose-convention"), PoseConvention::kXyzFixedDeg);
  std::fprintf(stderr, "lpcal plan: proposing %d scans ...\n", po.scans);
  ProposedPlan p = ProposePlan(options, po);
  if (!p.computed) {
    for (const std::string& w : p.warnings) std::fprintf(stderr, "lpcal plan: %s\n", w.c_str());
    throw InputError(config_path, "", p.warnings.empty() ? "no plan proposed" : p.warnings[0]);
  }
  p.scans.scans.pose_convention = ToString(convention);
  const PlanRecord record = RecordOfPlan(p.scans.scans, p.prediction, options);
  WritePlanFile(record, out_path);
  std::printf("%zu candidate scans (stand-off %.1f-%.1f mm, tilts up to %.1f deg), %d sweeps\n",
              p.candidates, po.standoff_min_mm, po.standoff_max_mm, po.tilt_max_deg, p.sweeps);
  if (p.unreachable > 0) {
    std::printf("%zu candidates left out: the arm model (uncertainty.arm) does not reach them\n",
                p.unreachable);
  }
  std::printf("%-20s %10s %8s %8s\n", "scan", "stand-off", "rx", "ry");
  for (const ScanPlanEntry& e : p.entries) {
    std::printf("%-20s %10.1f %8.1f %8.1f\n", e.id.c_str(), e.standoff_mm, e.rx_deg, e.ry_deg);
  }
  std::printf("\n%-7s %-4s %12s %12s %8s\n", "param", "unit", "std", "paper plan", "ratio");
  for (int i = 0; i < kNumParams; ++i) {
    if (!options.optimize[i]) continue;
    const double a = p.prediction.covariance.Std(i), b = p.paper.covariance.Std(i);
    const bool judged = std::find(p.criterion.begin(), p.criterion.end(), i) != p.criterion.end();
    std::printf("%-7s %-4s %12.4g %12.4g %8.3f%s\n", ParamName(i), ParamTable()[i].unit, a, b,
                a / b, judged ? " *" : "");
  }
  std::printf(
      "\n* the criterion: geometric mean of std / the paper plan's %.3f, largest %.3f (limit "
      "%.2f)\nexpected DEV %.4f mm\n",
      p.geometric_mean_ratio, p.max_ratio, po.max_ratio, p.prediction.expected_dev_mm);
  for (const std::string& w : p.prediction.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s (lpcal simulate --plan %s simulates it)\n", out_path.c_str(),
              out_path.c_str());
  return 0;
}

}  // namespace

int RunPlan(int argc, char** argv) {
  Args args(
      "plan",
      "Predicts, before any scan is taken, the uncertainty that a calibration from a set\n"
      "of robot poses will have: the plate ray-traced from the configuration's nominal\n"
      "cell (its hand-eye, plate pose and intrinsics) at the poses of --scans (their\n"
      "detections are not used), then the calibration's own covariance with the stated\n"
      "detection noise and robot accuracy (uncertainty.u_robot_mm ...). Writes\n"
      "lpcal-plan/1 (docs/formats.md). With --propose N (no --scans): proposes N scans\n"
      "within the stated limits that lower the predicted std of f, L, alpha and the\n"
      "hand-eye against the paper's plan (solver/plan_proposal.h); lpcal simulate --plan\n"
      "simulates them.",
      {{"scans", "FILE",
        "the robot poses: a scans file (lpcal-scans/1), or a plan (lpcal-plan/1: its poses "
        "alone)",
        ""},
       {"image", "W,H", "with a plan as --scans, and --propose: the camera's image size (pixels)",
        "659,494"},
       {"propose", "N", "propose N scans instead (the poses written to --out)", ""},
       {"profiles", "N", "--propose: profiles a scan (over the paper's 119 mm)", "53"},
       {"standoff", "MIN,MAX", "--propose: the stand-off range (mm; 100 = mid-range)", "75,125"},
       {"tilt-max", "DEG", "--propose: the largest tilt about X_R and about Y_R", "20"},
       {"max-ratio", "R",
        "--propose: no criterion parameter's std above R x the paper plan's (1.1 leaves room "
        "for the spread of real calibrations: docs/plan-and-verify.md)",
        "1.1"},
       {"pose-convention", "NAME", "--propose: the robot poses' convention in --out",
        "xyz_fixed_deg"},
       {"config", "FILE", "the nominal cell and the settings (lpcal-config/1 or a result)", ""},
       {"out", "FILE", "the plan (lpcal-plan/1)", ""},
       {"sigma-v", "PX",
        "the detection noise on v (std; default: the configuration's uncertainty.u_v_px, "
        "or 0.1 px, the paper's simulation, where that is from the data)",
        ""},
       {"threads", "N", "threads (0: all cores; overrides the configuration)", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string out_path = args.Required("out");
  if (args.Has("propose")) return ProposeAPlan(args, out_path);
  CommandInputs in;
  if (args.Has("scans") && LooksLikePlanFile(args.Get("scans"))) {
    // A plan's poses alone (lpcal plan --propose's, or edited): no detections needed.
    in.scans_path = args.Get("scans");
    in.config_path = args.Required("config");
    RefuseOverwrite(out_path, in.scans_path);
    in.options = ReadNominalCell(args, out_path);
    const std::pair<int, int> image = ImageSize(args);
    in.scans = ScansOfPlan(ReadPlanFile(in.scans_path), image.first, image.second);
  } else {
    InputFlags flags;
    flags.require_free = true;
    flags.check_data = false;  // the detections are not used
    in = ReadCommandInputs(args, {out_path}, flags);
  }
  const std::string refusal = PlanRefusal(in.scans, in.options);
  if (!refusal.empty()) throw UsageError(refusal);
  const double sigma_v = StatedSigmaV(args, in.options);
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
