// The configuration that goes with a simulation (written by `lpcal simulate`, used by
// `lpcal montecarlo`): the paper's Table A1 initial values (the plate's: Table A1's offset
// from the paper's truth, added to the simulated plate's pose), its fixed parameters at the
// truth, the simulated robot's accuracy as the stated one (options.uncertainty), and DEV_max
// raised to 1.2 x the data's own noise floor when that floor is near or above the paper's
// 0.11 mm (so that the status says whether the fit reached the floor, not whether the
// simulated robot is better than the paper's).
#ifndef LPCAL_SOLVER_SIMULATION_CONFIG_H_
#define LPCAL_SOLVER_SIMULATION_CONFIG_H_

#include "model/scan_set.h"
#include "model/simulator.h"
#include "solver/calibration_options.h"

namespace lpcal {

struct SimulationConfig {
  CalibrationOptions options;
  double dev_truth_mm = 0.0;  // the gated exact-plate DEV of the data at the truth
};

SimulationConfig ConfigForSimulation(const SimulationOptions& simulation, const ScanSet& scans);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_SIMULATION_CONFIG_H_
