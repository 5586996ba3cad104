#include "solver/plan.h"

#include <cmath>

#include "solver/data_checks.h"
#include "solver/observations.h"

namespace lpcal {

SimulationOptions NominalCellSimulation(const CalibrationOptions& options, int width, int height) {
  SimulationOptions so;
  so.truth = options.values;
  so.plate = options.plate;
  so.width = width;
  so.height = height;
  so.sigma_v_px = 0.0;
  so.robot_translation_mm = so.robot_rotation_deg = so.robot_jitter_mm = 0.0;
  so.threads = options.lm.threads;
  return so;
}

std::string PlanRefusal(const ScanSet& scans, const CalibrationOptions& options) {
  if (scans.SensorXz()) {
    return "the scans are sensor_xz pairs: a plan is predicted for image_v scans (a camera's "
           "rows) only, so far";
  }
  if (options.hand_eye_start == StartSource::kAuto || options.plate_start == StartSource::kAuto) {
    return "the configuration's hand-eye or plate is \"auto\": a plan needs their nominal values "
           "(the cell it predicts for)";
  }
  if (scans.scans.empty()) return "the scans file holds no scan";
  const std::string error = options.Check();
  if (!error.empty()) return "invalid options: " + error;
  return "";
}

PlanPrediction PredictPlan(const ScanSet& scans, const CalibrationOptions& requested,
                           double sigma_v_px) {
  PlanPrediction out;
  CalibrationOptions options = requested;
  if (const std::optional<DataProblem> p = AdaptToScans(scans, &options)) {
    out.warnings.push_back("invalid options: " + p->place + " " + p->what);
    return out;
  }
  if (const std::string refusal = PlanRefusal(scans, options); !refusal.empty()) {
    out.warnings.push_back(refusal);
    return out;
  }
  // 1. The nominal cell ray-traced at the scans' poses, noise-free.
  SimulationOptions so = NominalCellSimulation(options, scans.width, scans.height);
  for (const Scan& scan : scans.scans) {
    so.poses.push_back(scan.base_from_flange);
    so.scan_ids.push_back(scan.id);
  }
  const SimulationOutput sim = Simulate(so);
  out.stats = sim.stats;
  // 2. The information sums at the nominal values, over the final stage's points.
  const Observations obs = BuildObservations(sim.scans, options.clip, options.reduction);
  out.points = obs.NumPoints();
  if (out.points <= 30) {
    out.warnings.push_back("only " + std::to_string(out.points) +
                           " points land on the plate from these poses at the nominal cell");
    return out;
  }
  const PlateSurface surface(options.lm.blend_schedule_mm.back());
  InformationSums sums = AccumulateInformation(
      obs, options.values, options.plate, surface, PointLoss::Squared(),
      options.lm.final_stage_residual, options.uncertainty, options.lm.threads);
  // 3. The stated noise in place of the measured one.
  sums.noise.sigma_v = sigma_v_px;
  sums.noise.triplets = kMinNoiseTriplets;
  const double sum_s2 = sums.sum_s2 > 0.0 ? sums.sum_s2 : static_cast<double>(sums.points);
  sums.sum_sq = sigma_v_px * sigma_v_px * sum_s2 + sums.trace_robot;
  out.sigma_v_px = sigma_v_px;
  out.covariance = CovarianceFromInformation(sums, options.optimize, options.weight,
                                             options.uncertainty, options.stated_u);
  out.identifiability = AnalyzeIdentifiability(out.covariance, options.uncertainty);
  for (const std::string& w : out.covariance.warnings) out.warnings.push_back(w);
  for (const std::string& w : out.identifiability.warnings) out.warnings.push_back(w);
  // 4. The DEV at the true parameters.
  out.expected_dev_mm = std::sqrt(sums.sum_sq / static_cast<double>(sums.points));
  out.computed = out.covariance.computed;
  return out;
}

}  // namespace lpcal
