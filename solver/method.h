// The one signature both optimizers share (solver/lm_calibration.h, the default; and
// solver/powell_calibration.h, the paper's): from the observations and the options (which
// passed Check()), starting at options.values, a method returns its solution, its own stop
// rule's verdict and its records. solver/calibrate.h picks one by options.method and does
// everything around it (checks, DEV, uncertainty, warnings); neither method knows the other.
#ifndef LPCAL_SOLVER_METHOD_H_
#define LPCAL_SOLVER_METHOD_H_

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "solver/calibration_options.h"
#include "solver/calibration_result.h"
#include "solver/deviation.h"
#include "solver/observations.h"

namespace lpcal {

// What a method is handed besides the data and the options.
struct MethodContext {
  IterationCallbackFn on_iteration;           // after every iteration (may be empty)
  const std::atomic<bool>* cancel = nullptr;  // true: stop after the iteration under way
  std::function<double()> elapsed;            // seconds since the calibration began
  DevSummary initial_dev;                     // the reported DEV at options.values
  double Seconds() const { return elapsed ? elapsed() : 0.0; }
};

struct MethodOutcome {
  ParamVector values{};
  bool usable = true;      // the solution can be used (Ceres' Summary::IsSolutionUsable)
  bool converged = false;  // the method's own stop rule was met
  bool cancelled = false;  // stopped through MethodContext::cancel
  std::vector<StageRecord> stages;
  std::vector<ShiftSearchRecord> shift_searches;
  std::vector<AttemptRecord> attempts;
  std::vector<GaugeHold> gauge;               // the parameters held for null directions (gauge.h)
  std::optional<AutoStartResult> auto_start;  // LM: the fallback's search, when it ran
  int plate_quarter_turns = 0;                // solver/pitch_shift.h, NearestPlateTwin
  int plate_exact_twins = 1;
  double plate_twin_distance_deg = 0.0;
  std::vector<IterationRecord> history;
  std::vector<std::string> warnings;
  // The reported DEV (exact plate, the configuration's gate) at `values`, when the method
  // computed it there (LM, after its last stage); else the orchestrator computes it.
  std::optional<DevSummary> dev;
  // LM's final stage in the detection form: the roots of its last evaluation
  // (solver/covariance.h, FinalStageRows); empty otherwise.
  FinalStageRows final_rows;
  int iterations = 0;
  long evaluations = 0;
  long jacobian_evaluations = 0;
};

using MethodFn = MethodOutcome (*)(const Observations&, const CalibrationOptions&,
                                   const MethodContext&);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_METHOD_H_
