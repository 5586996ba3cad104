// `lpcal-plan/1` (../shared/FORMATS.md, docs/formats.md): a scan plan's robot poses and the
// uncertainty predicted for them (solver/plan.h), written by `lpcal plan` and read back typed.
#ifndef LPCAL_IO_PLAN_IO_H_
#define LPCAL_IO_PLAN_IO_H_

#include <string>
#include <vector>

#include "io/pose_convention.h"
#include "model/parameters.h"
#include "model/pose.h"
#include "model/scan_set.h"
#include "solver/plan.h"

namespace lpcal {

constexpr const char* kPlanFormat = "lpcal-plan/1";

struct PlanRecord {
  PoseConvention convention = PoseConvention::kXyzFixedDeg;
  std::vector<std::string> scan_ids;
  std::vector<std::vector<Rigid3<double>>> poses;  // base_from_flange per scan, profile
  // Per parameter (NaN: not free, or undetermined): the chosen estimate's and both.
  ParamVector predicted_std{}, predicted_std_robot{}, predicted_std_independent{};
  std::vector<std::string> undetermined;
  double sigma_v_px = 0.0;
  // The robot's error the prediction took (solver/covariance.h): "arm" with its stated errors.
  RobotErrorModel robot_model = RobotErrorModel::kRigidPerScan;
  ArmErrors arm_errors;
  double u_robot_mm = 0.0, u_robot_deg = 0.0, u_jitter_mm = 0.0;
  double expected_dev_mm = 0.0;
  size_t points = 0;
  std::vector<std::string> warnings;
};

// The record of a prediction for `scans` (their poses, ids and convention).
PlanRecord RecordOfPlan(const ScanSet& scans, const PlanPrediction& prediction,
                        const CalibrationOptions& options);
// Atomically (io/atomic_file.h).
void WritePlanFile(const PlanRecord& plan, const std::string& path);
// Throws InputError naming the file and the place of a missing or malformed field.
PlanRecord ReadPlanFile(const std::string& path);
// Whether the file begins as a plan does ("format": "lpcal-plan/1" within its first 4 KiB,
// where lpcal writes it): a plan given where scans are read (lpcal plan --scans). False for
// anything but a regular file (a pipe is read once, as scans: a plan must be a file).
bool LooksLikePlanFile(const std::string& path);
// A plan's scans as a scans file without detections (every v NaN), images width x height:
// the poses a plan is predicted for.
ScanSet ScansOfPlan(const PlanRecord& plan, int width, int height);

}  // namespace lpcal

#endif  // LPCAL_IO_PLAN_IO_H_
