#include "solver/simulation_config.h"

#include <algorithm>
#include <cmath>

#include "solver/deviation.h"
#include "solver/observations.h"

namespace lpcal {

SimulationConfig ConfigForSimulation(const SimulationOptions& o, const ScanSet& scans) {
  SimulationConfig out;
  CalibrationOptions& config = out.options;
  for (int i = 0; i < kNumParams; ++i) {
    if (!config.optimize[i]) config.values[i] = o.truth[i];
  }
  // A factory scale error is what the calibration is to find: the nominal 1 to start from.
  config.values[kSX] = config.values[kSZ] = 1.0;
  // Sensor-frame scans have no camera: its parameters held fixed (stated, so that the
  // configuration file says so).
  if (scans.SensorXz()) {
    for (int i = 0; i < kNumCameraIntrinsics; ++i) {
      config.optimize[i] = false;
      config.optimize_stated[i] = true;
    }
  }
  // The plate's initial pose: Table A1's offset from the paper's truth, from wherever the
  // simulated plate lies (Table A1 itself for the paper's plate).
  const ParamVector paper = PaperTruth();
  for (int i = kPlateOffset; i < kNumParams; ++i) {
    config.values[i] = o.truth[i] + (DefaultParamValues()[i] - paper[i]);
  }
  // The simulated robot's accuracy (per-scan rigid error), or for a 6-axis arm (which has no
  // such numbers) the defaults a user who does not know better states.
  if (!o.arm) {
    config.uncertainty.u_robot_mm = o.robot_translation_mm;
    config.uncertainty.u_robot_deg = o.robot_rotation_deg;
    config.uncertainty.u_jitter_mm = o.robot_jitter_mm;
  }
  const Observations obs = BuildObservations(scans, config.clip, config.reduction);
  out.dev_truth_mm = ExactDev(obs, o.truth, config).dev_mm;
  config.dev_max_mm = std::max(config.dev_max_mm, std::ceil(120.0 * out.dev_truth_mm) / 100.0);
  return out;
}

}  // namespace lpcal
