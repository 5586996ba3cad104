#include "io/plan_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "io/json_file.h"
#include "io/json_reader.h"

namespace lpcal {

namespace {

using ojson = nlohmann::ordered_json;

}  // namespace

PlanRecord RecordOfPlan(const ScanSet& scans, const PlanPrediction& prediction,
                        const CalibrationOptions& options) {
  PlanRecord p;
  FromString(scans.pose_convention, &p.convention);  // the scans' (checked by their reader)
  for (const Scan& s : scans.scans) {
    p.scan_ids.push_back(s.id);
    p.poses.push_back(s.base_from_flange);
  }
  const CovarianceEstimate& c = prediction.covariance;
  for (int i = 0; i < kNumParams; ++i) {
    p.predicted_std[i] = c.Std(i);
    p.predicted_std_robot[i] = p.predicted_std_independent[i] = std::nan("");
  }
  for (size_t a = 0; a < c.params.size(); ++a) {
    p.predicted_std_robot[c.params[a]] = c.StdAt(c.robot, a);
    p.predicted_std_independent[c.params[a]] = c.StdAt(c.independent, a);
    if (c.undetermined[a]) p.undetermined.push_back(ParamName(c.params[a]));
  }
  p.sigma_v_px = prediction.sigma_v_px;
  p.robot_model = options.uncertainty.robot_model;
  p.arm_errors = options.uncertainty.arm_errors;
  p.u_robot_mm = options.uncertainty.u_robot_mm;
  p.u_robot_deg = options.uncertainty.u_robot_deg;
  p.u_jitter_mm = options.uncertainty.u_jitter_mm;
  p.expected_dev_mm = prediction.expected_dev_mm;
  p.points = prediction.points;
  p.warnings = prediction.warnings;
  return p;
}

void WritePlanFile(const PlanRecord& plan, const std::string& path) {
  ParamFlags free{};
  for (int i = 0; i < kNumParams; ++i) free[i] = !std::isnan(plan.predicted_std_robot[i]);
  for (const std::string& name : plan.undetermined) {
    if (const std::optional<int> i = FindParam(name)) free[*i] = true;
  }
  ojson scans = ojson::array();
  const int n = PoseNumbers(plan.convention);
  for (size_t s = 0; s < plan.poses.size(); ++s) {
    ojson poses = ojson::array();
    for (const Rigid3<double>& T : plan.poses[s]) {
      std::vector<double> numbers(n);
      ConventionFromRigid(plan.convention, T, numbers.data());
      poses.push_back(numbers);
    }
    scans.push_back({{"id", plan.scan_ids[s]}, {"poses", poses}});
  }
  ojson j = {{"format", kPlanFormat},
             {"pose_convention", ToString(plan.convention)},
             {"scans", scans},
             {"predicted_std", ParamNumbersJson(plan.predicted_std, free)},
             {"predicted_std_robot", ParamNumbersJson(plan.predicted_std_robot, free)},
             {"predicted_std_independent", ParamNumbersJson(plan.predicted_std_independent, free)},
             {"undetermined", plan.undetermined},
             {"sigma_v_px", plan.sigma_v_px},
             {"robot_model", ToString(plan.robot_model)},
             {"u_robot_mm", plan.u_robot_mm},
             {"u_robot_deg", plan.u_robot_deg},
             {"u_jitter_mm", plan.u_jitter_mm},
             {"expected_dev_mm", plan.expected_dev_mm},
             {"points", plan.points},
             {"warnings", plan.warnings}};
  if (plan.robot_model == RobotErrorModel::kArm) {  // as in a result's uncertainty
    j["u_joint_offset_deg"] = plan.arm_errors.joint_offset_deg;
    j["u_link_mm"] = plan.arm_errors.link_mm;
    j["u_twist_deg"] = plan.arm_errors.twist_deg;
    j["u_joint_noise_deg"] = plan.arm_errors.joint_noise_deg;
  }
  WriteJsonFile(j, path);
}

PlanRecord ReadPlanFile(const std::string& path) {
  const ojson j = ReadJsonFile(path);
  const JsonReader r(path);
  r.ExpectObject(j, "");
  PlanRecord p;
  r.ExpectFormat(j, kPlanFormat);
  p.convention = r.Choice(r.Required(j, "pose_convention", ""), "pose_convention",
                          PoseConvention::kXyzFixedDeg);
  const int n = PoseNumbers(p.convention);
  const ojson& scans = r.ExpectArray(r.Required(j, "scans", ""), "scans");
  for (size_t s = 0; s < scans.size(); ++s) {
    const std::string at = "scans[" + std::to_string(s) + "]";
    const ojson& scan = r.ExpectObject(scans[s], at);
    p.scan_ids.push_back(r.String(r.Required(scan, "id", at), at + ".id"));
    const ojson& poses = r.ExpectArray(r.Required(scan, "poses", at), at + ".poses");
    if (poses.empty()) r.Fail(at + ".poses", "is empty (no profile)");
    std::vector<Rigid3<double>> rigid;
    for (size_t k = 0; k < poses.size(); ++k) {
      const std::string pk = at + ".poses[" + std::to_string(k) + "]";
      const ojson& pose = r.ExpectArray(poses[k], pk);
      if (static_cast<int>(pose.size()) != n) {
        r.Fail(pk, "has " + std::to_string(pose.size()) + " values, expected " + std::to_string(n) +
                       " (" + PoseNumbersDescription(p.convention) + ")");
      }
      std::vector<double> numbers(n);
      for (int i = 0; i < n; ++i)
        numbers[i] = r.Number(pose[i], pk + "[" + std::to_string(i) + "]");
      const PoseDefect defect = CheckConventionPose(p.convention, numbers.data());
      if (!defect.what.empty()) r.Fail(pk, defect.what);
      rigid.push_back(RigidFromConvention(p.convention, numbers.data()));
    }
    p.poses.push_back(std::move(rigid));
  }
  p.predicted_std = r.ParamNumbers(r.Required(j, "predicted_std", ""), "predicted_std");
  if (const ojson* v = JsonReader::Find(j, "predicted_std_robot")) {
    p.predicted_std_robot = r.ParamNumbers(*v, "predicted_std_robot");
  }
  if (const ojson* v = JsonReader::Find(j, "predicted_std_independent")) {
    p.predicted_std_independent = r.ParamNumbers(*v, "predicted_std_independent");
  }
  auto number = [&](const char* key, double* out) {
    if (const ojson* v = JsonReader::Find(j, key)) *out = r.NumberOrNull(*v, key);
  };
  number("sigma_v_px", &p.sigma_v_px);
  if (const ojson* v = JsonReader::Find(j, "robot_model")) {
    p.robot_model = r.Choice(*v, "robot_model", RobotErrorModel::kRigidPerScan);
  }
  number("u_joint_offset_deg", &p.arm_errors.joint_offset_deg);
  number("u_link_mm", &p.arm_errors.link_mm);
  number("u_twist_deg", &p.arm_errors.twist_deg);
  number("u_joint_noise_deg", &p.arm_errors.joint_noise_deg);
  number("u_robot_mm", &p.u_robot_mm);
  number("u_robot_deg", &p.u_robot_deg);
  number("u_jitter_mm", &p.u_jitter_mm);
  number("expected_dev_mm", &p.expected_dev_mm);
  if (const ojson* v = JsonReader::Find(j, "warnings")) {
    const ojson& a = r.ExpectArray(*v, "warnings");
    for (size_t k = 0; k < a.size(); ++k) {
      p.warnings.push_back(r.String(a[k], "warnings[" + std::to_string(k) + "]"));
    }
  }
  return p;
}

bool LooksLikePlanFile(const std::string& path) {
  // Only a regular file is sniffed: reading the head of a pipe (/dev/stdin) would consume it
  // before the scans reader gets it.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t f = head.find("\"format\"");
  return f != std::string::npos &&
         head.find(std::string("\"") + kPlanFormat + "\"", f) != std::string::npos;
}

ScanSet ScansOfPlan(const PlanRecord& plan, int width, int height) {
  ScanSet s;
  s.width = width;
  s.height = height;
  s.pose_convention = ToString(plan.convention);
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    Scan scan;
    scan.id = plan.scan_ids[k];
    scan.base_from_flange = plan.poses[k];
    scan.v.assign(plan.poses[k].size() * static_cast<size_t>(width), std::nan(""));
    s.scans.push_back(std::move(scan));
  }
  return s;
}

}  // namespace lpcal
