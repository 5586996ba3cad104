#include "io/result_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/config_io.h"
#include "io/input_error.h"
#include "io/json_file.h"
#include "io/json_reader.h"

#ifndef LPCAL_VERSION
#define LPCAL_VERSION "unknown"
#endif

namespace lpcal {

using ojson = nlohmann::ordered_json;

const char* LpcalVersion() { return LPCAL_VERSION; }

namespace {

// The contract's parameters object: every parameter's value, std (from `covariance`: null
// for a fixed or undetermined parameter, or without one),
// optimized flag and unit, plus its initial value when given.
ojson ParametersJson(const ParamVector& values, const ParamFlags& optimized,
                     const ParamVector* initial, const CovarianceEstimate* covariance = nullptr) {
  ojson params = ojson::object();
  for (int i = 0; i < kNumParams; ++i) {
    const double std = covariance ? covariance->Std(i) : std::nan("");
    ojson p = {{"value", values[i]}, {"std", NumberOrNull(std)}, {"optimized", optimized[i]}};
    if (initial) p["initial"] = (*initial)[i];
    p["unit"] = ParamTable()[i].unit;
    params[ParamName(i)] = p;
  }
  return params;
}

// docs/formats.md, "robot_frames": the hand-eye and plate in the scans' convention, their
// std, and the lines to type into the controller (io/robot_frames.h).
ojson RobotFramesJson(const ParamVector& values, const CovarianceEstimate& covariance,
                      const std::string& convention_name) {
  PoseConvention convention = PoseConvention::kXyzFixedDeg;
  if (!FromString(convention_name, &convention)) {
    throw std::invalid_argument("RobotFramesJson: unknown pose convention \"" + convention_name +
                                "\"");
  }
  const RobotFrames f = RobotFramesOf(values, covariance, convention);
  const int n = PoseNumbers(convention);
  auto numbers = [n](const std::array<double, kMaxPoseNumbers>& v) {
    ojson a = ojson::array();
    for (int i = 0; i < n; ++i) a.push_back(NumberOrNull(v[i]));
    return a;
  };
  return {{"convention", ToString(convention)}, {"tool", numbers(f.tool.numbers)},
          {"plate", numbers(f.plate.numbers)},  {"tool_std", numbers(f.tool.std)},
          {"plate_std", numbers(f.plate.std)},  {"controller", ControllerLines(f)}};
}

ojson Matrix(const Eigen::MatrixXd& m) {
  ojson rows = ojson::array();
  for (int a = 0; a < m.rows(); ++a) {
    ojson row = ojson::array();
    for (int b = 0; b < m.cols(); ++b) row.push_back(NumberOrNull(m(a, b)));
    rows.push_back(row);
  }
  return rows;
}

// docs/formats.md, "uncertainty".
ojson UncertaintyJson(const CalibrationResult& r, const UncertaintyOptions& o) {
  const CovarianceEstimate& c = r.covariance;
  ojson j;
  j["computed"] = c.computed;
  if (!c.computed) return j;
  ojson names = ojson::array();
  for (int i : c.params) names.push_back(ParamName(i));
  ojson std_ind = ojson::object(), std_rob = ojson::object();
  ojson undetermined = ojson::array();
  for (size_t a = 0; a < c.params.size(); ++a) {
    if (c.undetermined[a]) undetermined.push_back(ParamName(c.params[a]));
    std_ind[ParamName(c.params[a])] = NumberOrNull(c.StdAt(c.independent, a));
    std_rob[ParamName(c.params[a])] = NumberOrNull(c.StdAt(c.robot, a));
  }
  j["std_is"] = ToString(c.estimate);
  // How the robot estimate takes the robot's error (solver/covariance.h); "arm": the arm's
  // stated errors beside it (its DH table is in the configuration).
  j["robot_model"] = ToString(o.robot_model);
  if (o.robot_model == RobotErrorModel::kArm) {
    j["u_joint_offset_deg"] = o.arm_errors.joint_offset_deg;
    j["u_link_mm"] = o.arm_errors.link_mm;
    j["u_twist_deg"] = o.arm_errors.twist_deg;
    j["u_joint_noise_deg"] = o.arm_errors.joint_noise_deg;
  }
  j["u_robot_mm"] = o.u_robot_mm;
  j["u_robot_deg"] = o.u_robot_deg;
  j["u_jitter_mm"] = o.u_jitter_mm;
  j["points"] = c.points;
  j["points_pulled"] = c.points_pulled;  // beyond the final stage's Huber c (solver/covariance.h)
  j["rank"] = c.rank;
  j["svd_threshold"] = o.svd_threshold;
  j["residual_std_mm"] = std::sqrt(c.s2_mm2);
  j["detection_std_mm"] = std::sqrt(c.sigma2_mm2);
  j["detection_std_px"] = c.sigma_v_px;
  // > 0: sigma_v measured from that many flat-top second differences (solver/detection_noise.h);
  // 0: from the residuals' budget (solver/covariance.h).
  j["detection_std_second_differences"] = c.sigma_v_triplets;
  j["parameters"] = names;
  j["undetermined"] = undetermined;  // they carry a null direction: no std
  j["std_independent"] = std_ind;
  j["std_robot"] = std_rob;
  if (c.stated.rows() == static_cast<Eigen::Index>(c.params.size())) {
    // The fixed parameters' stated u (type B) and each free parameter's std from them alone
    // (included in std_independent and std_robot: solver/covariance.h).
    ojson stated_u = ojson::object(), std_stated = ojson::object();
    for (Eigen::Index q = 0; q < c.stated_u.size(); ++q) {
      if (!(c.stated_u[q] > 0.0)) continue;
      stated_u[q < kNumParams ? ParamName(q) : PlateToleranceName(q - kNumParams)] = c.stated_u[q];
    }
    for (size_t a = 0; a < c.params.size(); ++a) {
      std_stated[ParamName(c.params[a])] = NumberOrNull(c.StdAt(c.stated, a));
    }
    j["stated_u"] = stated_u;
    j["std_stated"] = std_stated;
  }
  j["covariance"] = Matrix(c.Chosen());
  j["correlation"] = Matrix(c.Correlation());
  j["singular_values_weighted"] = std::vector<double>(
      c.singular_values.data(), c.singular_values.data() + c.singular_values.size());
  j["singular_values_normalized"] = std::vector<double>(
      c.normalized_singular_values.data(),
      c.normalized_singular_values.data() + c.normalized_singular_values.size());
  const Identifiability& id = r.identifiability;
  ojson weak = ojson::array();
  for (const WeakDirection& d : id.weak) {
    ojson comps = ojson::object();
    for (const auto& [param, v] : d.components) comps[ParamName(param)] = v;
    weak.push_back(
        {{"relative_singular_value", d.relative},
         {"null", d.null},
         {"parameters", comps},
         {"fix", d.recommend_fix >= 0 ? ojson(ParamName(d.recommend_fix)) : ojson(nullptr)}});
  }
  ojson pairs = ojson::array();
  for (const CorrelatedPair& p : id.correlated) {
    pairs.push_back({{"a", ParamName(p.a)}, {"b", ParamName(p.b)}, {"rho", p.rho}});
  }
  ojson fix = ojson::array();
  for (int i : id.recommend_fix) fix.push_back(ParamName(i));
  j["identifiability"] = {{"weak_directions", weak},
                          {"correlated_pairs", pairs},
                          {"correlation_threshold", o.correlation_threshold},
                          {"recommend_fix", fix}};
  return j;
}

// docs/formats.md, "gum_budget".
ojson GumJson(const GumBudget& g) {
  ojson j;
  j["computed"] = g.computed;
  if (!g.computed) return j;
  auto axes = [](const std::array<double, 4>& a) {
    return ojson{{"X", a[0]}, {"Y", a[1]}, {"Z", a[2]}, {"euclidean", a[3]}};
  };
  j["reference"] = {{"scan_index", g.scan},
                    {"profile", g.profile},
                    {"u_px", g.u_px},
                    {"v_px", g.v_px},
                    {"point_in_plate_mm", g.point_mm}};
  j["u_u_px"] = g.u_u_px;
  j["u_v_px"] = g.u_v_px;
  j["u_v_from_data"] = g.u_v_from_data;
  j["u_v_points"] = g.u_v_points;
  j["u_robot_mm"] = g.u_robot_mm;
  j["u_robot_deg"] = g.u_robot_deg;
  j["u_jitter_mm"] = g.u_jitter_mm;
  if (g.robot_arm) j["robot_model"] = "arm";  // the robot line holds the arm's error too
  j["covariance_estimate"] = ToString(g.covariance_estimate);
  ojson sens = ojson::object();
  for (int i = 0; i < kNumParams; ++i) {
    sens[ParamName(i)] = {g.c_param[0][i], g.c_param[1][i], g.c_param[2][i]};
  }
  sens["u"] = g.c_u;
  sens["v"] = g.c_v;
  j["sensitivity_mm_per_unit"] = sens;
  j["budget_mm"] = {{"detection", axes(g.detection)},
                    {"robot", axes(g.robot)},
                    {"transformation", axes(g.transformation)},
                    {"stated", axes(g.stated)},
                    {"combined", axes(g.combined)}};
  return j;
}

}  // namespace

ojson ParametersResultJson(const ParamVector& values, const ParamFlags& optimized, double dev_mm) {
  ojson j;
  j["format"] = kResultFormat;
  j["status"] = {{"converged", true}, {"warnings", ojson::array()}};
  j["dev_mm"] = NumberOrNull(dev_mm);
  j["parameters"] = ParametersJson(values, optimized, nullptr);
  return j;
}

ojson ResultToJson(const CalibrationResult& r, const CalibrationOptions& options,
                   const Provenance& provenance) {
  ojson j;
  j["format"] = kResultFormat;
  j["status"] = {{"converged", r.converged}, {"warnings", r.warnings}};
  j["dev_mm"] = NumberOrNull(r.dev_mm);
  j["dev_initial_mm"] = NumberOrNull(r.dev_initial_mm);
  j["parameters"] = ParametersJson(r.values, r.optimized, &r.initial, &r.covariance);
  j["points"] = {{"in_data", r.points_in_data},        {"used", r.points_used},
                 {"accepted", r.points_accepted},      {"rejected", r.points_rejected},
                 {"gate_mm", NumberOrNull(r.gate_mm)}, {"profiles_used", r.profiles_used}};
  j["deviations"] = {{"over", "the points used that the final gate accepts"},
                     {"mean_mm", NumberOrNull(r.final_dev.mean_mm)},
                     {"std_mm", NumberOrNull(r.final_dev.std_mm)},
                     {"skewness", NumberOrNull(r.final_dev.skewness)},
                     {"kurtosis", NumberOrNull(r.final_dev.kurtosis)}};
  ojson stages = ojson::array();
  for (const StageRecord& s : r.stages) {
    // Each profile's own k tau_j (solver/point_loss.h), summarized: its least, median, largest.
    ojson profile_floors = nullptr;
    if (s.loss_profile_floor_mm && !s.loss_profile_floor_mm->empty()) {
      std::vector<double> f = *s.loss_profile_floor_mm;
      std::sort(f.begin(), f.end());
      profile_floors = {{"min", f.front()}, {"median", f[f.size() / 2]}, {"max", f.back()}};
    }
    stages.push_back({{"blend_mm", s.blend_mm},
                      {"blur_mm", s.blur_mm},
                      {"extrinsics_only", s.extrinsics_only},
                      {"loss", ToString(s.loss)},
                      {"loss_scale_mm", s.loss_scale_mm},
                      {"loss_detection_px", s.loss_detection_px},
                      {"loss_floor_mm", s.loss_floor_mm},
                      {"loss_floor_profiles_mm", profile_floors},
                      {"profile_stride", s.profile_stride},
                      {"gate_mm", s.gate_mm},
                      {"residual", ToString(s.residual)},
                      {"iterations", s.iterations},
                      {"termination", s.termination},
                      {"message", s.message},
                      {"evaluations", s.evaluations},
                      {"closing_step_std", NumberOrNull(s.closing_step_std)},
                      {"closing_step_expected_after_std", NumberOrNull(s.closing_predicted_std)},
                      {"dev_mm", NumberOrNull(s.dev_mm)}});
  }
  ojson shift_searches = ojson::array();  // solver/pitch_shift.h
  for (const ShiftSearchRecord& s : r.shift_searches) {
    shift_searches.push_back({{"after_stage", s.stage},
                              {"best_shift_pitches", {s.shift_x, s.shift_y}},
                              {"share_beyond_cap_in_place", s.score_current},
                              {"share_beyond_cap_at_best", s.score_best},
                              {"points", s.points},
                              {"applied", s.applied},
                              {"ambiguous", s.ambiguous}});
  }
  ojson attempts = ojson::array();  // solver/lm_calibration.h: a failed fit retried
  for (const AttemptRecord& a : r.attempts) {
    attempts.push_back({{"plan", a.plan},
                        {"converged", a.converged},
                        {"dev_mm", NumberOrNull(a.dev_mm)},
                        {"score", a.score},
                        {"kept", a.kept}});
  }
  ojson gauge = ojson::array();  // solver/gauge.h: held at the start value by the solve
  for (const GaugeHold& h : r.gauge) {
    ojson comps = ojson::object();
    for (const auto& [param, v] : h.components) comps[ParamName(param)] = v;
    gauge.push_back({{"parameter", ParamName(h.param)},
                     {"value", h.value},
                     {"relative_singular_value", h.relative},
                     {"null", h.null},
                     {"direction", comps}});
  }
  ojson start = {{"hand_eye", ToString(r.hand_eye_start)}, {"plate", ToString(r.plate_start)}};
  if (r.auto_start) {  // solver/auto_start.h
    const AutoStartResult& a = *r.auto_start;
    start["auto"] = {{"role", r.auto_start_fallback ? "fallback" : "start"},
                     {"found", a.failure.empty()},
                     {"failure", a.failure},
                     {"points", a.points},
                     {"rotations_scored", a.rotations_scored},
                     {"rotations_refined", a.rotations_refined},
                     {"plane_score", a.plane_score},
                     {"plane_score_next_distinct", a.plane_score_second},
                     {"period_contrast", a.period_contrast},
                     {"plate_candidates", a.plate_candidates},
                     {"in_plane_score", a.in_plane_score},
                     {"in_plane_score_next", a.in_plane_score_second},
                     {"plate_exact_twins", a.plate_twins}};
  }
  j["solver"] = {{"method", ToString(r.method)},
                 {"start", start},
                 {"iterations", r.iterations},
                 {"evaluations", r.evaluations},
                 {"jacobian_evaluations", r.jacobian_evaluations},
                 {"final_step",
                  {{"std", NumberOrNull(r.final_step_std)},
                   {"max_share_of_std", NumberOrNull(r.final_step_max_share)},
                   {"redone", r.closing_step_redone}}},
                 {"stages", stages},
                 {"shift_searches", shift_searches},
                 {"attempts", attempts},
                 {"gauge", gauge},
                 {"plate_twin",
                  {{"turned_deg", 90 * r.plate_quarter_turns},
                   {"exact_twins", r.plate_exact_twins},
                   {"from_start_deg", r.plate_twin_distance_deg}}}};
  ojson history = ojson::array();
  for (const IterationRecord& h : r.history) {
    history.push_back({{"method", ToString(h.method)},
                       {"stage", h.stage},
                       {"iteration", h.iteration},
                       {"blend_mm", h.blend_mm},
                       {"blur_mm", h.blur_mm},
                       {"cost", h.cost},
                       {"dev_mm", NumberOrNull(h.dev_mm)},
                       {"evaluations", h.evaluations}});
  }
  j["history"] = history;
  j["uncertainty"] = UncertaintyJson(r, options.uncertainty);
  j["gum_budget"] = GumJson(r.gum);
  j["robot_frames"] = RobotFramesJson(r.values, r.covariance, provenance.pose_convention);
  j["configuration"] = ConfigToJson(options);
  j["provenance"] = {
      {"lpcal_version", LpcalVersion()},  {"git_revision", LpcalGitRevision()},
      {"scans", provenance.scans_path},   {"scans_sha256", provenance.scans_sha256},
      {"config", provenance.config_path}, {"config_sha256", provenance.config_sha256},
      {"command", provenance.command}};
  ojson per_iteration = ojson::array();
  for (const IterationRecord& h : r.history) per_iteration.push_back(h.seconds);
  ojson stage_times = ojson::array();
  for (const StageRecord& s : r.stages) {
    stage_times.push_back({{"total_s", s.seconds},
                           {"residuals_s", s.seconds_residuals},
                           {"jacobians_s", s.seconds_jacobians},
                           {"linear_solver_s", s.seconds_linear_solver},
                           {"minimizer_s", s.seconds_minimizer}});
  }
  j["timing"] = {{"setup_s", r.seconds_setup},
                 {"auto_start_s", r.auto_start ? ojson(r.auto_start->seconds) : ojson(nullptr)},
                 {"stages", stage_times},
                 {"solve_s", r.seconds_solve},
                 {"uncertainty_s", r.seconds_uncertainty},
                 {"total_s", r.seconds_total},
                 {"iteration_end_s", per_iteration}};
  return j;
}

void WriteResultFile(const CalibrationResult& result, const CalibrationOptions& options,
                     const Provenance& provenance, const std::string& path) {
  WriteJsonFile(ResultToJson(result, options, provenance), path);
}

ojson LocateToJson(const LocateResult& r, const CalibrationOptions& options,
                   const Provenance& provenance, const LocateSource& source) {
  CalibrationOptions recorded = options;
  recorded.optimize = r.fit.optimized;
  ojson j = ResultToJson(r.fit, recorded, provenance);
  ojson std_fit = ojson::object(), std_cal = ojson::object(), std_total = ojson::object();
  for (int k = 0; k < kPoseSize; ++k) {
    const char* name = ParamName(kPlateOffset + k);
    std_fit[name] = NumberOrNull(std::sqrt(r.fit_covariance(k, k)));
    std_cal[name] = NumberOrNull(std::sqrt(r.calibration_covariance(k, k)));
    std_total[name] = NumberOrNull(r.Std(k));
    j["parameters"][name]["std"] = NumberOrNull(r.Std(k));
  }
  j["locate"] = {{"calibration", source.calibration_path},
                 {"calibration_sha256", source.calibration_sha256},
                 {"calibration_covariance_used", r.has_calibration_covariance},
                 {"std_fit", std_fit},
                 {"std_calibration", std_cal},
                 {"std", std_total},
                 {"covariance", Matrix(r.covariance)}};
  return j;
}

void WriteLocateFile(const LocateResult& located, const CalibrationOptions& options,
                     const Provenance& provenance, const LocateSource& source,
                     const std::string& path) {
  WriteJsonFile(LocateToJson(located, options, provenance, source), path);
}

void WriteTruthFile(const SimulationOptions& o, const SimulationStats& st,
                    const SimulationConfig& config, const std::string& preset,
                    const std::string& path) {
  ojson truth = ParametersResultJson(o.truth, config.options.optimize, config.dev_truth_mm);
  truth["simulation"] = {{"preset", preset},
                         {"seed", o.seed},
                         {"profiles_per_scan", o.profiles_per_scan},
                         {"step_mm", o.step_mm},
                         {"sigma_v_px", o.sigma_v_px},
                         {"robot_translation_mm", o.robot_translation_mm},
                         {"robot_rotation_deg", o.robot_rotation_deg},
                         {"robot_jitter_mm", o.robot_jitter_mm},
                         {"outlier_fraction", o.outlier_fraction},
                         {"dropout_fraction", o.dropout_fraction},
                         {"points", st.detected},
                         {"hidden", st.hidden},
                         {"off_plate", st.off_plate},
                         {"off_image", st.off_image},
                         {"ambiguous", st.ambiguous}};
  if (!o.poses.empty()) {  // explicit poses (lpcal simulate --plan): no profile count or step
    truth["simulation"]["profiles_per_scan"] = nullptr;
    truth["simulation"]["step_mm"] = nullptr;
    truth["simulation"]["explicit_poses"] = true;
  }
  if (o.arm) {  // model/arm.h
    truth["simulation"]["arm"] = {{"cell_seed", o.arm_cell_seed},
                                  {"joint_offset_deg", o.arm_errors.joint_offset_deg},
                                  {"link_mm", o.arm_errors.link_mm},
                                  {"twist_deg", o.arm_errors.twist_deg},
                                  {"joint_noise_deg", o.arm_errors.joint_noise_deg}};
  }
  truth["note"] =
      "dev_mm is the gated exact-plate DEV of the simulated (noisy) data at the true "
      "parameters";
  WriteJsonFile(truth, path);
}

void WriteConfigFile(const CalibrationOptions& options, const std::string& comment,
                     const std::string& path) {
  ojson j = ConfigToJson(options);
  if (!comment.empty()) j["comment"] = comment;
  WriteJsonFile(j, path);
}

namespace {

// The keyed reads of a result file: absent keys read as their fallback, numbers may be null
// (NaN, docs/formats.md); each on JsonReader's typed reads (io/json_reader.h).
class RecordReader : public JsonReader {
 public:
  using JsonReader::JsonReader;
  double NumberAt(const ojson& j, const char* key, const std::string& place,
                  double fallback = std::nan("")) const {
    const ojson* v = Find(j, key);
    return v ? NumberOrNull(*v, Join(place, key)) : fallback;
  }
  long IntegerAt(const ojson& j, const char* key, const std::string& place) const {
    const ojson* v = Find(j, key);
    return v ? Integer(*v, Join(place, key)) : 0;
  }
  bool BoolAt(const ojson& j, const char* key, const std::string& place, bool fallback) const {
    const ojson* v = Find(j, key);
    return v ? Bool(*v, Join(place, key)) : fallback;
  }
  template <typename E>
  E ChoiceAt(const ojson& j, const char* key, const std::string& place, E fallback) const {
    const ojson* v = Find(j, key);
    return v ? Choice(*v, Join(place, key), fallback) : fallback;
  }
  // fn(object, its place) for each element of the array j[key] (absent: none); each element
  // must be an object.
  template <typename Fn>
  void Objects(const ojson& j, const char* key, const std::string& place, Fn fn) const {
    const ojson* a = Find(j, key);
    if (!a) return;
    const std::string at = Join(place, key);
    ExpectArray(*a, at);
    for (size_t k = 0; k < a->size(); ++k) {
      const std::string element = at + "[" + std::to_string(k) + "]";
      fn(ExpectObject((*a)[k], element), element);
    }
  }
};

// A direction's components, {"name": component, ...}, in the file's order.
std::vector<std::pair<int, double>> ReadComponents(const RecordReader& r, const ojson& comps,
                                                   const std::string& at) {
  r.ExpectObject(comps, at);
  std::vector<std::pair<int, double>> out;
  for (auto it = comps.begin(); it != comps.end(); ++it) {
    const std::optional<int> i = FindParam(it.key());
    if (!i) r.Fail(at + "." + it.key(), "is not a parameter");
    out.push_back({*i, r.NumberOrNull(*it, at + "." + it.key())});
  }
  return out;
}

void ReadUncertainty(const RecordReader& r, const ojson& u, ResultRecord::Uncertainty* out) {
  const std::string place = "uncertainty";
  r.ExpectObject(u, place);
  out->computed = r.BoolAt(u, "computed", place, false);
  if (!out->computed) return;
  out->std_is = r.ChoiceAt(u, "std_is", place, CovarianceType::kRobot);
  out->robot_model = r.ChoiceAt(u, "robot_model", place, RobotErrorModel::kRigidPerScan);
  out->u_robot_mm = r.NumberAt(u, "u_robot_mm", place);
  out->u_robot_deg = r.NumberAt(u, "u_robot_deg", place);
  out->u_jitter_mm = r.NumberAt(u, "u_jitter_mm", place);
  if (const ojson* d = r.Find(u, "detection_std_px")) {
    out->detection_std_px = r.NumberOrNull(*d, place + ".detection_std_px");
  }
  const ojson* names = r.Find(u, "parameters");
  if (!names) r.Fail(place + ".parameters", "missing");
  r.ExpectArray(*names, place + ".parameters");
  for (size_t a = 0; a < names->size(); ++a) {
    out->params.push_back(r.Param((*names)[a], place + ".parameters[" + std::to_string(a) + "]"));
  }
  out->std_robot.fill(std::nan(""));
  out->std_independent.fill(std::nan(""));
  for (const auto& [key, target] :
       {std::pair<const char*, ParamVector*>{"std_robot", &out->std_robot},
        {"std_independent", &out->std_independent}}) {
    const ojson* m = r.Find(u, key);
    if (!m) continue;
    r.ExpectObject(*m, JsonReader::Join(place, key));
    for (auto it = m->begin(); it != m->end(); ++it) {
      const std::string at = JsonReader::Join(place, key) + "." + it.key();
      const std::optional<int> i = FindParam(it.key());
      if (!i) r.Fail(at, "is not a parameter");
      (*target)[*i] = r.NumberOrNull(*it, at);
    }
  }
  const size_t n = out->params.size();
  out->correlation = Eigen::MatrixXd::Zero(n, n);
  if (const ojson* c = r.Find(u, "correlation")) {
    const std::string at = place + ".correlation";
    if (!c->is_array() || c->size() != n)
      r.Fail(at, "must be a square array over uncertainty.parameters");
    for (size_t a = 0; a < n; ++a) {
      const ojson& row = (*c)[a];
      const std::string row_at = at + "[" + std::to_string(a) + "]";
      if (!row.is_array() || row.size() != n)
        r.Fail(row_at, "must be a row of " + std::to_string(n) + " (one per parameter)");
      for (size_t b = 0; b < n; ++b) {
        const double rho = r.NumberOrNull(row[b], row_at + "[" + std::to_string(b) + "]");
        out->correlation(a, b) = std::isfinite(rho) ? rho : 0.0;
      }
    }
  }
  const ojson* id = r.Find(u, "identifiability");
  if (!id) return;
  const std::string id_at = place + ".identifiability";
  r.ExpectObject(*id, id_at);
  out->has_identifiability = true;
  out->correlation_threshold = r.NumberAt(*id, "correlation_threshold", id_at);
  r.Objects(*id, "weak_directions", id_at, [&](const ojson& d, const std::string& at) {
    WeakDirection w;
    w.relative = r.NumberAt(d, "relative_singular_value", at);
    w.null = r.BoolAt(d, "null", at, false);
    if (const ojson* comps = r.Find(d, "parameters")) {
      w.components = ReadComponents(r, *comps, at + ".parameters");
    }
    if (const ojson* fix = r.Find(d, "fix"); fix && !fix->is_null()) {
      w.recommend_fix = r.Param(*fix, at + ".fix");
    }
    out->weak.push_back(std::move(w));
  });
  r.Objects(*id, "correlated_pairs", id_at, [&](const ojson& p, const std::string& at) {
    CorrelatedPair c;
    const ojson* a = r.Find(p, "a");
    const ojson* b = r.Find(p, "b");
    if (!a || !b) r.Fail(at, "must name \"a\" and \"b\"");
    c.a = r.Param(*a, at + ".a");
    c.b = r.Param(*b, at + ".b");
    c.rho = r.NumberAt(p, "rho", at);
    out->correlated.push_back(c);
  });
}

void ReadGum(const RecordReader& r, const ojson& g, GumBudget* out) {
  const std::string place = "gum_budget";
  r.ExpectObject(g, place);
  out->computed = r.BoolAt(g, "computed", place, false);
  if (!out->computed) return;
  if (const ojson* ref = r.Find(g, "reference")) {
    const std::string at = place + ".reference";
    r.ExpectObject(*ref, at);
    out->scan = static_cast<int>(r.IntegerAt(*ref, "scan_index", at));
    out->profile = static_cast<int>(r.IntegerAt(*ref, "profile", at));
    out->u_px = r.NumberAt(*ref, "u_px", at);
    out->v_px = r.NumberAt(*ref, "v_px", at);
  }
  out->u_u_px = r.NumberAt(g, "u_u_px", place);
  out->u_v_px = r.NumberAt(g, "u_v_px", place);
  out->u_v_from_data = r.BoolAt(g, "u_v_from_data", place, false);
  out->u_v_points = static_cast<size_t>(r.IntegerAt(g, "u_v_points", place));
  out->u_robot_mm = r.NumberAt(g, "u_robot_mm", place);
  out->u_robot_deg = r.NumberAt(g, "u_robot_deg", place);
  out->u_jitter_mm = r.NumberAt(g, "u_jitter_mm", place);
  out->robot_arm =
      r.ChoiceAt(g, "robot_model", place, RobotErrorModel::kRigidPerScan) == RobotErrorModel::kArm;
  out->covariance_estimate = r.ChoiceAt(g, "covariance_estimate", place, CovarianceType::kRobot);
  auto three = [&](const ojson& v, const std::string& at, std::array<double, 3>* x) {
    if (!v.is_array() || v.size() != 3) r.Fail(at, "must hold 3 numbers (X_R, Y_R, Z_R)");
    for (int a = 0; a < 3; ++a) (*x)[a] = r.NumberOrNull(v[a], at + "[" + std::to_string(a) + "]");
  };
  for (auto& row : out->c_param) row.fill(std::nan(""));
  if (const ojson* sens = r.Find(g, "sensitivity_mm_per_unit")) {
    const std::string at = place + ".sensitivity_mm_per_unit";
    r.ExpectObject(*sens, at);
    for (auto it = sens->begin(); it != sens->end(); ++it) {
      const std::string key_at = at + "." + it.key();
      std::array<double, 3> x{};
      three(*it, key_at, &x);
      if (it.key() == "u") {
        out->c_u = x;
      } else if (it.key() == "v") {
        out->c_v = x;
      } else {
        const std::optional<int> i = FindParam(it.key());
        if (!i) r.Fail(key_at, "is neither a parameter nor u or v");
        for (int a = 0; a < 3; ++a) out->c_param[a][*i] = x[a];
      }
    }
  }
  if (const ojson* b = r.Find(g, "budget_mm")) {
    const std::string at = place + ".budget_mm";
    r.ExpectObject(*b, at);
    const std::pair<const char*, std::array<double, 4>*> rows[] = {
        {"detection", &out->detection},
        {"robot", &out->robot},
        {"transformation", &out->transformation},
        {"stated", &out->stated},
        {"combined", &out->combined}};
    for (const auto& [key, target] : rows) {
      const ojson* v = r.Find(*b, key);
      target->fill(std::nan(""));
      if (!v) continue;
      const std::string row_at = JsonReader::Join(at, key);
      r.ExpectObject(*v, row_at);
      const char* axes[] = {"X", "Y", "Z", "euclidean"};
      for (int a = 0; a < 4; ++a) (*target)[a] = r.NumberAt(*v, axes[a], row_at);
    }
  }
}

void ReadRobotFrames(const RecordReader& r, const ojson& f, ResultRecord* out) {
  const std::string place = "robot_frames";
  r.ExpectObject(f, place);
  const ojson* name = r.Find(f, "convention");
  if (!name) r.Fail(place, "\"convention\" is missing");
  out->robot_frames.convention =
      r.Choice(*name, place + ".convention", PoseConvention::kXyzFixedDeg);
  const int n = PoseNumbers(out->robot_frames.convention);
  auto numbers = [&](const char* key, bool required, std::array<double, kMaxPoseNumbers>* v) {
    v->fill(std::nan(""));
    const ojson* a = r.Find(f, key);
    if (!a) {
      if (required) r.Fail(place, std::string("\"") + key + "\" is missing");
      return;
    }
    const std::string at = r.Join(place, key);
    r.ExpectArray(*a, at);
    if (static_cast<int>(a->size()) != n) {
      r.Fail(at, "has " + std::to_string(a->size()) + " numbers, expected " + std::to_string(n) +
                     " (" + PoseNumbersDescription(out->robot_frames.convention) + ")");
    }
    for (int i = 0; i < n; ++i) {
      const std::string element = at + "[" + std::to_string(i) + "]";
      (*v)[i] = required ? r.Number((*a)[i], element) : r.NumberOrNull((*a)[i], element);
    }
  };
  numbers("tool", true, &out->robot_frames.tool.numbers);
  numbers("plate", true, &out->robot_frames.plate.numbers);
  numbers("tool_std", false, &out->robot_frames.tool.std);
  numbers("plate_std", false, &out->robot_frames.plate.std);
  out->has_robot_frames = true;
}

}  // namespace

ResultRecord ParseResultRecord(const ojson& j, const std::string& name) {
  const RecordReader r(name);
  const ojson* format = j.is_object() ? r.Find(j, "format") : nullptr;
  if (!format || !format->is_string() || format->get<std::string>() != kResultFormat) {
    r.Fail("format",
           std::string(format && format->is_string() ? "is \"" + format->get<std::string>() + "\": "
                                                     : "missing: ") +
               "this needs a calibration result (\"" + kResultFormat + "\")");
  }
  ResultRecord out;
  // The contract's status, stated first by the report: never "no warnings" for a file that
  // does not say.
  const ojson* status = r.Find(j, "status");
  if (!status || !status->is_object() || !status->contains("converged") ||
      !(*status)["converged"].is_boolean() || !status->contains("warnings") ||
      !(*status)["warnings"].is_array()) {
    r.Fail("status", "must hold \"converged\" (true or false) and \"warnings\" (an array)");
  }
  out.converged = (*status)["converged"].get<bool>();
  for (const ojson& w : (*status)["warnings"]) {
    out.warnings.push_back(r.String(w, "status.warnings"));
  }
  out.configuration = ParseConfig(j, name, /*require_free=*/false);
  out.dev_mm = r.NumberAt(j, "dev_mm", "");
  out.dev_initial_mm = r.NumberAt(j, "dev_initial_mm", "");
  out.initial.fill(std::nan(""));
  out.std.fill(std::nan(""));
  const ojson& params = j["parameters"];  // ParseConfig checked that it is there
  for (int i = 0; i < kNumParams; ++i) {
    const ojson* p = r.Find(params, ParamName(i));
    if (!p || !p->is_object()) continue;
    const std::string at = std::string("parameters.") + ParamName(i);
    out.initial[i] = r.NumberAt(*p, "initial", at);
    out.std[i] = r.NumberAt(*p, "std", at);
  }
  if (const ojson* p = r.Find(j, "points")) {
    r.ExpectObject(*p, "points");
    out.has_points = true;
    out.points_in_data = static_cast<size_t>(r.IntegerAt(*p, "in_data", "points"));
    out.points_used = static_cast<size_t>(r.IntegerAt(*p, "used", "points"));
    out.points_accepted = static_cast<size_t>(r.IntegerAt(*p, "accepted", "points"));
    out.points_rejected = static_cast<size_t>(r.IntegerAt(*p, "rejected", "points"));
    out.gate_mm = r.NumberAt(*p, "gate_mm", "points");
  } else {
    out.gate_mm = std::nan("");
  }
  if (const ojson* s = r.Find(j, "solver")) {
    r.ExpectObject(*s, "solver");
    out.has_solver = true;
    out.method = r.ChoiceAt(*s, "method", "solver", SolverMethod::kLm);
    out.iterations = static_cast<int>(r.IntegerAt(*s, "iterations", "solver"));
    r.Objects(*s, "gauge", "solver", [&](const ojson& g, const std::string& at) {
      GaugeHold h;
      const ojson* name = r.Find(g, "parameter");
      if (!name) r.Fail(at + ".parameter", "is missing");
      h.param = r.Param(*name, at + ".parameter");
      h.value = r.NumberAt(g, "value", at);
      h.relative = r.NumberAt(g, "relative_singular_value", at);
      h.null = r.BoolAt(g, "null", at, false);
      if (const ojson* comps = r.Find(g, "direction")) {
        h.components = ReadComponents(r, *comps, at + ".direction");
      }
      out.gauge.push_back(std::move(h));
    });
  }
  r.Objects(j, "history", "", [&](const ojson& it, const std::string& at) {
    IterationRecord rec;
    rec.method = r.ChoiceAt(it, "method", at, SolverMethod::kLm);
    rec.stage = static_cast<int>(r.IntegerAt(it, "stage", at));
    rec.iteration = static_cast<int>(r.IntegerAt(it, "iteration", at));
    rec.cost = r.NumberAt(it, "cost", at, 0.0);
    rec.dev_mm = r.NumberAt(it, "dev_mm", at);
    out.history.push_back(rec);
  });
  if (const ojson* u = r.Find(j, "uncertainty")) ReadUncertainty(r, *u, &out.uncertainty);
  if (const ojson* g = r.Find(j, "gum_budget")) ReadGum(r, *g, &out.gum);
  if (const ojson* f = r.Find(j, "robot_frames")) ReadRobotFrames(r, *f, &out);
  if (const ojson* p = r.Find(j, "provenance"); p && p->is_object()) {
    if (const ojson* v = r.Find(*p, "lpcal_version"))
      out.lpcal_version = r.String(*v, "provenance.lpcal_version");
    if (const ojson* v = r.Find(*p, "git_revision"))
      out.git_revision = r.String(*v, "provenance.git_revision");
  }
  return out;
}

ResultRecord RecordOfResult(const CalibrationResult& result, const CalibrationOptions& options,
                            const Provenance& provenance, const std::string& name) {
  return ParseResultRecord(ResultToJson(result, options, provenance), name);
}

ResultRecord ReadResultFile(const std::string& path) {
  return ParseResultRecord(ReadJsonFile(path), path);
}

}  // namespace lpcal
