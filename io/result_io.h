// Writer of `lpcal-result/1` (docs/formats.md): status, DEV, every parameter, and the
// project's own fields (points, stages, per-iteration history, configuration, provenance,
// timing). Timing is kept in its own top-level "timing" object so that the rest of the file
// is identical between runs on the same inputs.
#ifndef LPCAL_IO_RESULT_IO_H_
#define LPCAL_IO_RESULT_IO_H_

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "io/json_file.h"
#include "io/robot_frames.h"
#include "model/simulator.h"
#include "solver/calibrate.h"
#include "solver/locate.h"
#include "solver/simulation_config.h"

namespace lpcal {

// Where a result came from: the inputs by name and SHA-256 of their contents (as read), the
// command line. The seed and every setting are in the result's full configuration.
struct Provenance {
  std::string scans_path;
  std::string config_path;
  std::string command;
  std::string scans_sha256;
  std::string config_sha256;
  // The scans' pose convention (io/pose_convention.h): robot_frames is written in it.
  std::string pose_convention = "xyz_fixed_deg";
};

nlohmann::ordered_json ResultToJson(const CalibrationResult& result,
                                    const CalibrationOptions& options,
                                    const Provenance& provenance);

// The result file of a calibration, atomically.
void WriteResultFile(const CalibrationResult& result, const CalibrationOptions& options,
                     const Provenance& provenance, const std::string& path);

// lpcal locate's file: the fit as a result whose parameters' std is the located std (the
// fit's and the calibration's own), and the "locate" section (docs/formats.md): the
// calibration it used (name, SHA-256), the std of each part and the 6 x 6 covariance.
struct LocateSource {
  std::string calibration_path;
  std::string calibration_sha256;
};
nlohmann::ordered_json LocateToJson(const LocateResult& located, const CalibrationOptions& options,
                                    const Provenance& provenance, const LocateSource& source);
void WriteLocateFile(const LocateResult& located, const CalibrationOptions& options,
                     const Provenance& provenance, const LocateSource& source,
                     const std::string& path);

// lpcal simulate's truth file: the true parameters as a result (dev_mm the DEV of the noisy
// data at the truth) with the "simulation" section (the set-up and the detection counts).
void WriteTruthFile(const SimulationOptions& simulation, const SimulationStats& stats,
                    const SimulationConfig& config, const std::string& preset,
                    const std::string& path);

// A configuration file (every default written) with a "comment" saying where it came from.
void WriteConfigFile(const CalibrationOptions& options, const std::string& comment,
                     const std::string& path);

// A result file read back, typed: what lpcal report and the HTML report (io/report_html.h)
// render from, whether the result was just computed (through ResultToJson) or read from a
// file another program may have written. Absent optional sections read as not computed;
// numbers written as null (NaN, docs/formats.md) read as NaN.
struct ResultRecord {
  bool converged = false;
  std::vector<std::string> warnings;
  double dev_mm = 0.0, dev_initial_mm = 0.0;
  // The recorded settings; its values and optimize flags are the parameters' final values
  // and which were free.
  CalibrationOptions configuration;
  ParamVector initial{}, std{};  // NaN where the file has none
  bool has_points = false;
  size_t points_in_data = 0, points_used = 0, points_accepted = 0, points_rejected = 0;
  double gate_mm = 0.0;
  bool has_solver = false;
  SolverMethod method = SolverMethod::kLm;
  int iterations = 0;
  std::vector<GaugeHold> gauge;          // solver.gauge (solver/gauge.h); absent: none
  std::vector<IterationRecord> history;  // stage, iteration, cost, dev_mm
  struct Uncertainty {
    bool computed = false;
    CovarianceType std_is = CovarianceType::kRobot;
    // Absent in files of older versions: the rigid per-scan model, the only one then.
    RobotErrorModel robot_model = RobotErrorModel::kRigidPerScan;
    double u_robot_mm = 0.0, u_robot_deg = 0.0, u_jitter_mm = 0.0;
    double detection_std_px = std::nan("");      // the result's sigma_v (absent: NaN)
    std::vector<int> params;                     // the free parameters, in the matrices' order
    ParamVector std_robot{}, std_independent{};  // NaN where none
    Eigen::MatrixXd correlation;
    bool has_identifiability = false;
    std::vector<WeakDirection> weak;
    std::vector<CorrelatedPair> correlated;
    double correlation_threshold = 0.0;
  } uncertainty;
  GumBudget gum;  // gum.computed false when absent
  // robot_frames (absent in files of older versions: has_robot_frames false).
  bool has_robot_frames = false;
  RobotFrames robot_frames;
  std::string lpcal_version, git_revision;
};

// Throws InputError naming `name` and the place of a missing or malformed field.
ResultRecord ParseResultRecord(const nlohmann::ordered_json& j, const std::string& name);
ResultRecord ReadResultFile(const std::string& path);
// The record of a result just computed: exactly what its file holds (written and read back
// through the format), `name` its file's.
ResultRecord RecordOfResult(const CalibrationResult& result, const CalibrationOptions& options,
                            const Provenance& provenance, const std::string& name);

// A result holding only parameter values (e.g. the truth of a simulation).
nlohmann::ordered_json ParametersResultJson(const ParamVector& values, const ParamFlags& optimized,
                                            double dev_mm);

const char* LpcalVersion();
const char* LpcalGitRevision();

}  // namespace lpcal

#endif  // LPCAL_IO_RESULT_IO_H_
