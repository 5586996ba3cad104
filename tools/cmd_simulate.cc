#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "io/config_io.h"
#include "io/plan_io.h"
#include "io/pose_convention.h"
#include "io/result_io.h"
#include "io/scans_io.h"
#include "model/simulator.h"
#include "solver/deviation.h"
#include "solver/simulation_config.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunSimulate(int argc, char** argv) {
  Args args(
      "simulate",
      "Simulates scans of the grooved reference plate with the paper's set-up: the laser\n"
      "sheet traced onto the exact plate, imaged through the distorted pinhole camera, then\n"
      "detection noise and robot pose error. Writes the scans (lpcal-scans/1), the true\n"
      "parameters (truth.json, lpcal-result/1) and an initial configuration (Table A1\n"
      "initial values; theta, cU, cV, k2, dU, dV fixed at the truth; lpcal-config/1).",
      {{"preset", "NAME",
        "paper | cnc | detection-only | arm (robot error 0.1 mm / 0.01 mm / none / a "
        "6-axis arm's kinematic errors, model/arm.h)",
        "paper"},
       {"cell-seed", "N", "arm: the seed of the cell's kinematic errors (default: --seed)", ""},
       {"arm-errors", "OFFSET,LINK,TWIST,NOISE",
        "arm: the std of the joint zero offsets (deg), link lengths (mm) and twists (deg), "
        "drawn once per cell, and of the joint noise per pose (deg)",
        "0.01,0.1,0.01,0.0005"},
       {"seed", "N", "seed of every random choice", "1"},
       {"profiles", "N", "profiles per scan (426 = the paper's full density)", "426"},
       {"out-dir", "DIR", "folder for scans.json, truth.json, config.json", "."},
       {"scans", "FILE", "scans file (default DIR/scans.json)", ""},
       {"truth", "FILE", "truth file (default DIR/truth.json)", ""},
       {"config", "FILE", "initial configuration (default DIR/config.json)", ""},
       {"sigma-v", "PX", "detection noise on v (std)", ""},
       {"outliers", "FRACTION", "share of gross outliers (v moved by up to +-20 px)", "0"},
       {"dropouts", "FRACTION", "share of detections dropped", "0"},
       {"plate-pose", "X,Y,Z,RX,RY,RZ",
        "the plate's true pose base_from_plate (mm, deg; default: the paper's)", ""},
       {"hand-eye", "X,Y,Z,RX,RY,RZ",
        "the sensor's true pose in the flange flange_from_sensor (mm, deg; default: the "
        "paper's; the configuration's start stays Table A1's, as after a remount)",
        ""},
       {"plan", "FILE",
        "simulate exactly the scans of a plan (lpcal-plan/1, lpcal plan): its poses, one per "
        "profile, in place of the paper's plan (--profiles, --standoff-shift do not apply)",
        ""},
       {"standoff-shift", "MM",
        "added to the paper plan's stand-offs (75, 100, 125 mm) of every scan", "0"},
       {"pose-convention", "NAME",
        "the robot poses' convention in the scans file (docs/formats.md)", "xyz_fixed_deg"},
       {"points", "FORM",
        "image_v (a camera's sub-pixel rows) or sensor_xz (a factory-calibrated "
        "profilometer's [x, z] pairs, docs/formats.md)",
        "image_v"},
       {"factory-scale-error", "EX,EZ",
        "sensor_xz: the factory calibration's relative scale errors of x and z (e.g. "
        "0.001,-0.002); the truth's sx, sz are 1/(1+EX), 1/(1+EZ)",
        "0,0"},
       {"threads", "N", "threads for the ray tracing (0: all cores)", "0"}});
  if (!args.Parse(argc, argv)) return 0;
  SimulationOptions o;
  try {
    o = PresetOptions(args.Get("preset"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--preset: ") + e.what());
  }
  o.seed = static_cast<uint64_t>(args.GetInt("seed"));
  o.arm_cell_seed =
      args.Has("cell-seed") ? static_cast<uint64_t>(args.GetInt("cell-seed")) : o.seed;
  if ((args.Has("cell-seed") || args.Has("arm-errors")) && !o.arm) {
    throw UsageError("--cell-seed and --arm-errors apply to --preset arm only");
  }
  const std::vector<double> arm_errors = ParseNumberList(args.Get("arm-errors"), "--arm-errors");
  if (arm_errors.size() != 4) throw UsageError("--arm-errors needs 4 numbers");
  o.arm_errors = {arm_errors[0], arm_errors[1], arm_errors[2], arm_errors[3]};
  // A pose flag's six numbers into the truth at `offset`.
  auto read_pose = [&](const std::string& flag, int offset) {
    if (!args.Has(flag)) return;
    const std::vector<double> pose = ParseNumberList(args.Get(flag), "--" + flag);
    if (pose.size() != kPoseSize)
      throw UsageError("--" + flag + " needs 6 numbers: x,y,z,rx,ry,rz");
    for (int k = 0; k < kPoseSize; ++k) o.truth[offset + k] = pose[k];
  };
  read_pose("plate-pose", kPlateOffset);
  read_pose("hand-eye", kHandEyeOffset);
  const double standoff_shift = args.GetDouble("standoff-shift");
  for (ScanPlanEntry& e : o.plan) e.standoff_mm += standoff_shift;
  o.profiles_per_scan = args.GetInt("profiles");
  if (o.profiles_per_scan < 2) throw UsageError("--profiles must be at least 2");
  // Keep the paper's 120 mm scan length at any density.
  o.step_mm = 0.28 * 425.0 / (o.profiles_per_scan - 1);
  std::optional<PoseConvention> plan_convention;
  if (args.Has("plan")) {
    if (args.Has("profiles") || args.Has("standoff-shift")) {
      throw UsageError(
          "--profiles and --standoff-shift do not apply with --plan (its poses are "
          "the scans)");
    }
    const PlanRecord plan = ReadPlanFile(args.Get("plan"));
    o.poses = plan.poses;
    o.scan_ids = plan.scan_ids;
    plan_convention = plan.convention;
  }
  if (args.Has("sigma-v")) o.sigma_v_px = args.GetDouble("sigma-v");
  o.outlier_fraction = args.GetDouble("outliers");
  o.dropout_fraction = args.GetDouble("dropouts");
  o.threads = args.GetInt("threads");
  const PoseConvention convention =
      plan_convention && !args.Has("pose-convention")
          ? *plan_convention
          : ParseChoice("--pose-convention", args.Get("pose-convention"),
                        PoseConvention::kXyzFixedDeg);
  const PointForm points = ParseChoice("--points", args.Get("points"), PointForm::kImageV);
  const std::vector<double> scale_error =
      ParseNumberList(args.Get("factory-scale-error"), "--factory-scale-error");
  if (scale_error.size() != 2 || std::abs(scale_error[0]) > 0.1 || std::abs(scale_error[1]) > 0.1) {
    throw UsageError("--factory-scale-error needs two fractions within +-0.1: EX,EZ");
  }
  if (points == PointForm::kImageV && (scale_error[0] != 0.0 || scale_error[1] != 0.0)) {
    throw UsageError("--factory-scale-error applies to --points sensor_xz only");
  }
  const std::string error = o.Check();
  if (!error.empty()) throw UsageError(error);
  const std::string dir = args.Get("out-dir");
  if (args.Has("out-dir")) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw UsageError("cannot create the folder " + dir + " (" + ec.message() + ")");
  }
  const std::string scans_path = args.Has("scans") ? args.Get("scans") : dir + "/scans.json";
  const std::string truth_path = args.Has("truth") ? args.Get("truth") : dir + "/truth.json";
  const std::string config_path = args.Has("config") ? args.Get("config") : dir + "/config.json";

  if (o.poses.empty()) {
    std::fprintf(stderr, "simulating %zu scans x %d profiles (preset %s, seed %llu) ...\n",
                 o.plan.size(), o.profiles_per_scan, args.Get("preset").c_str(),
                 static_cast<unsigned long long>(o.seed));
  } else {
    std::fprintf(stderr, "simulating the %zu scans of %s (preset %s, seed %llu) ...\n",
                 o.poses.size(), args.Get("plan").c_str(), args.Get("preset").c_str(),
                 static_cast<unsigned long long>(o.seed));
  }
  SimulationOutput sim = Simulate(o);
  if (points == PointForm::kSensorXz) {
    sim.scans = SensorFrameScans(sim.scans, o.truth, scale_error[0], scale_error[1]);
    o.truth[kSX] = TrueScaleCorrection(scale_error[0]);
    o.truth[kSZ] = TrueScaleCorrection(scale_error[1]);
  }
  sim.scans.pose_convention = ToString(convention);
  const SimulationStats& st = sim.stats;
  std::fprintf(stderr,
               "%zu points detected of %zu columns (hidden %zu, off plate %zu, off image %zu, "
               "ambiguous %zu, outliers %zu, dropouts %zu)\n",
               st.detected, st.columns, st.hidden, st.off_plate, st.off_image, st.ambiguous,
               st.outliers, st.dropouts);

  // The configuration: Table A1 initial values, the paper's fixed parameters at the truth,
  // the simulated robot's accuracy, DEV_max from the noise floor (solver/simulation_config.h).
  const SimulationConfig sc = ConfigForSimulation(o, sim.scans);
  const CalibrationOptions& config = sc.options;
  WriteScansFile(sim.scans, scans_path);
  WriteTruthFile(o, st, sc, args.Get("preset"), truth_path);
  WriteConfigFile(config,
                  "written by lpcal simulate: Table A1 initial values; theta, cU, cV, k2, "
                  "dU, dV fixed at the truth; dev_max_mm = max(0.11, 1.2 x the DEV of the "
                  "data at the truth)",
                  config_path);
  std::fprintf(stderr,
               "DEV of the data at the true parameters: %.5f mm (config dev_max_mm %.2f)\n"
               "wrote %s, %s, %s\n",
               sc.dev_truth_mm, config.dev_max_mm, scans_path.c_str(), truth_path.c_str(),
               config_path.c_str());
  return 0;
}

}  // namespace lpcal
