#include "io/config_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <set>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/input_error.h"
#include "io/json_file.h"
#include "io/json_reader.h"

namespace lpcal {

namespace {

using ojson = nlohmann::ordered_json;

using Reader = JsonReader;

void ParseParameters(const Reader& r, const ojson& params, bool is_result, CalibrationOptions* o) {
  r.ExpectObject(params, "parameters");
  std::array<std::string, kNumParams> auto_place;  // "parameters.X_SZ.value" where "auto"
  for (auto it = params.begin(); it != params.end(); ++it) {
    const std::string place = "parameters." + it.key();
    const auto index = FindParam(it.key());
    if (!index) {
      r.Fail(place, "\"" + it.key() + "\" is not a parameter (did you mean \"" +
                        NearestParamName(it.key()) + "\"?)");
    }
    const int i = *index;
    const ojson& p = it.value();
    if (p.is_number()) {  // shorthand: "f": 8.0
      o->values[i] = r.Number(p, place);
      o->value_left_out[i] = false;
      continue;
    }
    if (!p.is_object()) {
      r.Fail(place, "must be a number or an object {\"value\": ..., \"optimize\": ...}, is " +
                        Reader::TypeName(p));
    }
    if (is_result) {
      r.KnownKeys(p, place,
                  {"value", "std", "optimized", "optimize", "initial", "unit", "weight", "ri",
                   "truth", "error", "u"});
    } else {
      r.KnownKeys(p, place, {"value", "optimize", "weight", "ri", "unit", "u", "comment"});
    }
    if (!p.contains("value")) r.Fail(place, "\"value\" is missing");
    const bool pose = ParamTable()[i].group == ParamGroup::kHandEye ||
                      ParamTable()[i].group == ParamGroup::kPlate;
    if (!is_result && pose && p["value"].is_string() && p["value"].get<std::string>() == "auto") {
      auto_place[i] = place + ".value";  // checked per pose below
      o->value_left_out[i] = false;
    } else {
      o->values[i] = r.Number(p["value"], place + ".value");
      o->value_left_out[i] = false;
    }
    r.IfPresent(p, "u", place, [&](const ojson& v, const std::string& pl) {
      o->stated_u[i] = r.Number(v, pl);
      if (!(o->stated_u[i] >= 0.0)) r.Fail(pl, "must be >= 0 (a standard uncertainty)");
    });
    auto optimize = [&](const ojson& v, const std::string& pl) {
      o->optimize[i] = r.Bool(v, pl);
      o->optimize_stated[i] = true;
    };
    r.IfPresent(p, "optimize", place, optimize);
    if (is_result) r.IfPresent(p, "optimized", place, optimize);
    r.IfPresent(p, "weight", place, [&](const ojson& v, const std::string& pl) {
      o->weight[i] = r.Number(v, pl);
      if (!(o->weight[i] > 0.0)) r.Fail(pl, "must be > 0");
    });
    r.IfPresent(p, "ri", place, [&](const ojson& v, const std::string& pl) {
      o->ri[i] = r.Number(v, pl);
      if (!(o->ri[i] >= 0.0)) r.Fail(pl, "must be >= 0");
    });
    r.IfPresent(p, "unit", place, [&](const ojson& v, const std::string& pl) {
      const std::string unit = r.String(v, pl);
      if (unit != ParamTable()[i].unit) {
        r.Fail(pl, "is \"" + unit + "\" but " + it.key() + " is in " + ParamTable()[i].unit);
      }
    });
  }
  // "auto": all six of a pose or none (../FORMATS.md).
  const std::pair<int, StartSource*> poses[] = {{kHandEyeOffset, &o->hand_eye_start},
                                                {kPlateOffset, &o->plate_start}};
  for (const auto& [offset, start] : poses) {
    int first_auto = -1, first_number = -1;
    for (int i = offset; i < offset + kPoseSize; ++i) {
      if (!auto_place[i].empty() && first_auto < 0) first_auto = i;
      if (auto_place[i].empty() && first_number < 0) first_number = i;
    }
    if (first_auto < 0) continue;
    if (first_number >= 0) {
      r.Fail(auto_place[first_auto],
             std::string("is \"auto\" but ") + ParamName(first_number) +
                 " is not: \"auto\" goes on all six parameters of a pose or on none (" +
                 ParamName(offset) + " ... " + ParamName(offset + kPoseSize - 1) + ")");
    }
    *start = StartSource::kAuto;
  }
  for (int i = 0; i < kNumParams; ++i) {
    if (o->stated_u[i] > 0.0 && o->optimize[i]) {
      r.Fail("parameters." + std::string(ParamName(i)) + ".u",
             "is stated, but " + std::string(ParamName(i)) +
                 " is free: \"u\" is the uncertainty of a fixed value (set \"optimize\": false, "
                 "or leave \"u\" out: a free parameter's std comes from the fit)");
    }
  }
}

// One object of the configuration: each Read* takes a key if present; Finish() refuses the
// keys that nobody took (a typo must not be ignored silently).
class Section {
 public:
  Section(const Reader& r, const ojson& j, std::string place) : r_(r), j_(j), place_(place) {
    r_.ExpectObject(j_, place_);
  }
  void ReadNumber(const char* key, double* out) {
    if (const ojson* v = Take(key)) *out = r_.Number(*v, Place(key));
  }
  void ReadInteger(const char* key, int* out) {
    if (const ojson* v = Take(key)) *out = r_.Integer(*v, Place(key));
  }
  void ReadBool(const char* key, bool* out) {
    if (const ojson* v = Take(key)) *out = r_.Bool(*v, Place(key));
  }
  void ReadString(const char* key, std::string* out) {
    if (const ojson* v = Take(key)) *out = r_.String(*v, Place(key));
  }
  // A choice (solver/types.h), by its name.
  template <typename E>
  void ReadEnum(const char* key, E* out) {
    if (const ojson* v = Take(key)) *out = r_.Choice(*v, Place(key), *out);
  }
  template <typename T>
  void ReadList(const char* key, std::vector<T>* out) {
    const ojson* v = Take(key);
    if (!v) return;
    if (!v->is_array()) r_.Fail(Place(key), "must be an array");
    out->clear();
    for (size_t k = 0; k < v->size(); ++k) {
      const std::string place = Place(key) + "[" + std::to_string(k) + "]";
      if constexpr (std::is_same_v<T, int>) {
        out->push_back(r_.Integer((*v)[k], place));
      } else {
        out->push_back(r_.Number((*v)[k], place));
      }
    }
  }
  // A nested object, or nullptr when absent.
  const ojson* Child(const char* key) { return Take(key); }
  std::string Place(const char* key) const { return place_.empty() ? key : place_ + "." + key; }
  void Finish() const { r_.KnownKeys(j_, place_, taken_); }

 private:
  const ojson* Take(const char* key) {
    taken_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  const Reader& r_;
  const ojson& j_;
  const std::string place_;
  std::set<std::string> taken_;
};

// uncertainty.arm (docs/formats.md): the arm's DH table, its errors and the inverse's branch.
void ParseArm(const Reader& r, const ojson& j, const std::string& place, UncertaintyOptions* u) {
  Section s(r, j, place);
  if (const ojson* dh = s.Child("dh")) {
    const std::string at = s.Place("dh");
    r.ExpectArray(*dh, at);
    if (dh->size() != 6)
      r.Fail(at, "must hold 6 rows [a_mm, alpha_deg, d_mm, offset_deg], one per joint");
    for (size_t i = 0; i < 6; ++i) {
      const std::string row = at + "[" + std::to_string(i) + "]";
      const ojson& jr = (*dh)[i];
      r.ExpectArray(jr, row);
      if (jr.size() != 4) r.Fail(row, "must be [a_mm, alpha_deg, d_mm, offset_deg]");
      DhJoint& joint = u->arm[i];
      joint.a_mm = r.Number(jr[0], row + "[0]");
      joint.alpha_deg = r.Number(jr[1], row + "[1]");
      joint.d_mm = r.Number(jr[2], row + "[2]");
      joint.offset_deg = r.Number(jr[3], row + "[3]");
    }
  }
  s.ReadNumber("u_joint_offset_deg", &u->arm_errors.joint_offset_deg);
  s.ReadNumber("u_link_mm", &u->arm_errors.link_mm);
  s.ReadNumber("u_twist_deg", &u->arm_errors.twist_deg);
  s.ReadNumber("u_joint_noise_deg", &u->arm_errors.joint_noise_deg);
  std::vector<double> branch;
  s.ReadList("branch_deg", &branch);
  if (!branch.empty()) {
    if (branch.size() != u->arm_branch.size())
      r.Fail(s.Place("branch_deg"), "must hold 5 angles (joints 2 to 6 of the first pose's seed)");
    std::copy(branch.begin(), branch.end(), u->arm_branch.begin());
  }
  s.Finish();
}

void ParseSections(const Reader& r, const ojson& j, CalibrationOptions* o) {
  if (j.contains("plate")) {
    Section s(r, j["plate"], "plate");
    PlateGeometry& g = o->plate;
    s.ReadNumber("length_x_mm", &g.length_x);
    s.ReadNumber("width_y_mm", &g.width_y);
    s.ReadNumber("pitch_mm", &g.pitch);
    s.ReadNumber("radius_mm", &g.radius);
    s.ReadNumber("depth_mm", &g.depth);
    s.ReadNumber("central_radius_mm", &g.central_radius);
    s.ReadNumber("central_depth_mm", &g.central_depth);
    s.ReadNumber("bow_mm", &g.bow_mm);
    s.Finish();
  }
  if (j.contains("gate")) {
    Section s(r, j["gate"], "gate");
    s.ReadNumber("max_dz_mm", &o->gate.max_dz_mm);
    s.ReadNumber("max_dzf", &o->gate.max_dzf);
    s.ReadNumber("max_rejected_fraction", &o->gate.max_rejected_fraction);
    s.Finish();
  }
  if (j.contains("clipping")) {
    Section s(r, j["clipping"], "clipping");
    s.ReadInteger("first_profiles", &o->clip.first_profiles);
    s.ReadInteger("last_profiles", &o->clip.last_profiles);
    s.ReadInteger("left_columns", &o->clip.left_columns);
    s.ReadInteger("right_columns", &o->clip.right_columns);
    s.Finish();
  }
  if (j.contains("reduction")) {
    Section s(r, j["reduction"], "reduction");
    s.ReadInteger("dN", &o->reduction.dN);
    s.ReadInteger("dM", &o->reduction.dM);
    s.Finish();
  }
  if (j.contains("dev_max_mm")) o->dev_max_mm = r.Number(j["dev_max_mm"], "dev_max_mm");
  if (j.contains("solver")) {
    Section s(r, j["solver"], "solver");
    LmOptions& lm = o->lm;
    s.ReadEnum("method", &o->method);
    s.ReadList("blur_schedule_mm", &lm.blur_schedule_mm);
    s.ReadInteger("blur_profile_stride", &lm.blur_profile_stride);
    s.ReadBool("retry_with_hand_eye_rotation_held", &lm.retry_with_hand_eye_rotation_held);
    s.ReadBool("fallback_to_auto_start", &o->fallback_to_auto_start);
    s.ReadList("blend_schedule_mm", &lm.blend_schedule_mm);
    s.ReadList("stage_profile_stride", &lm.stage_profile_stride);
    s.ReadInteger("min_stage_points", &lm.min_stage_points);
    s.ReadInteger("max_stage_points", &lm.max_stage_points);
    s.ReadEnum("loss", &lm.loss);
    s.ReadEnum("final_stage_loss", &lm.final_stage_loss);
    s.ReadBool("final_stage_gated", &lm.final_stage_gated);
    s.ReadEnum("final_stage_residual", &lm.final_stage_residual);
    s.ReadNumber("huber_scale_mm", &lm.huber_scale_mm);
    s.ReadNumber("huber_auto_factor", &lm.huber_auto_factor);
    s.ReadNumber("huber_min_scale_mm", &lm.huber_min_scale_mm);
    s.ReadNumber("cauchy_scale_mm", &lm.cauchy_scale_mm);
    s.ReadNumber("cauchy_auto_factor", &lm.cauchy_auto_factor);
    s.ReadInteger("max_iterations_per_stage", &lm.max_iterations_per_stage);
    s.ReadNumber("function_tolerance", &lm.function_tolerance);
    s.ReadNumber("final_step_tolerance_std", &lm.final_step_tolerance_std);
    s.ReadNumber("parameter_tolerance", &lm.parameter_tolerance);
    s.ReadNumber("gradient_tolerance", &lm.gradient_tolerance);
    s.ReadNumber("early_stage_function_tolerance", &lm.early_stage_function_tolerance);
    s.ReadNumber("stage_before_final_function_tolerance",
                 &lm.stage_before_final_function_tolerance);
    s.ReadNumber("coarse_stage_function_tolerance", &lm.coarse_stage_function_tolerance);
    s.ReadEnum("linear_solver", &lm.linear_solver);
    s.ReadInteger("threads", &lm.threads);
    s.ReadBool("dev_every_iteration", &lm.dev_every_iteration);
    s.ReadBool("compress_jacobian", &lm.compress_jacobian);
    s.ReadBool("pitch_shift_search", &lm.pitch_shift_search);
    s.ReadInteger("max_pitch_shift_reruns", &lm.max_pitch_shift_reruns);
    s.ReadNumber("gauge_threshold", &lm.gauge_threshold);
    if (const ojson* pj = s.Child("powell")) {
      Section ps(r, *pj, s.Place("powell"));
      PowellCalibrationOptions& po = o->powell;
      ps.ReadInteger("max_iterations", &po.max_iterations);
      ps.ReadNumber("dev_tolerance", &po.dev_tolerance);
      ps.ReadInteger("seed", &po.seed);
      ps.ReadNumber("max_dz_mm", &po.max_dz_mm);
      ps.ReadNumber("coarse_blur_mm", &po.coarse_blur_mm);
      ps.ReadNumber("initial_step", &po.search.initial_step);
      ps.ReadNumber("line_tolerance", &po.search.line_tolerance);
      ps.ReadNumber("max_step", &po.search.max_step);
      ps.ReadNumber("sweep_tolerance", &po.search.sweep_tolerance);
      ps.ReadInteger("max_sweeps", &po.search.max_sweeps);
      int max_evaluations =
          static_cast<int>(std::min<long>(po.search.max_evaluations, 1000000000L));
      ps.ReadInteger("max_evaluations", &max_evaluations);
      po.search.max_evaluations = max_evaluations;
      ps.Finish();
    }
    s.Finish();
  }
  if (j.contains("uncertainty")) {
    Section s(r, j["uncertainty"], "uncertainty");
    UncertaintyOptions& u = o->uncertainty;
    s.ReadBool("enabled", &u.enabled);
    s.ReadEnum("estimate", &u.estimate);
    s.ReadNumber("u_robot_mm", &u.u_robot_mm);
    s.ReadNumber("u_robot_deg", &u.u_robot_deg);
    s.ReadNumber("u_jitter_mm", &u.u_jitter_mm);
    s.ReadEnum("robot_model", &u.robot_model);
    if (const ojson* aj = s.Child("arm")) ParseArm(r, *aj, s.Place("arm"), &u);
    if (u.robot_model == RobotErrorModel::kArm) {  // the arm's error replaces the rigid default
      for (const auto& [key, value] :
           {std::pair{"u_robot_mm", &u.u_robot_mm}, std::pair{"u_robot_deg", &u.u_robot_deg},
            std::pair{"u_jitter_mm", &u.u_jitter_mm}}) {
        if (!j["uncertainty"].contains(key)) *value = 0.0;
      }
    }
    s.ReadNumber("u_plate_pitch_mm", &u.u_plate_pitch_mm);
    s.ReadNumber("u_plate_depth_mm", &u.u_plate_depth_mm);
    s.ReadNumber("u_plate_flatness_mm", &u.u_plate_flatness_mm);
    s.ReadNumber("svd_threshold", &u.svd_threshold);
    s.ReadNumber("weak_threshold", &u.weak_threshold);
    s.ReadNumber("correlation_threshold", &u.correlation_threshold);
    s.ReadNumber("u_u_px", &u.u_u_px);
    s.ReadNumber("u_v_px", &u.u_v_px);
    s.Finish();
  }
}

}  // namespace

CalibrationOptions ParseConfig(const ojson& j, const std::string& name, bool require_free) {
  const Reader r(name);
  r.ExpectObject(j, "");
  if (!j.contains("format"))
    r.Fail("format", std::string("missing (expected \"") + kConfigFormat + "\")");
  const std::string format = r.String(j["format"], "format");
  CalibrationOptions o;
  o.value_left_out.fill(true);  // until a "value" is read
  if (format == kConfigFormat) {
    r.KnownKeys(j, "",
                {"format", "parameters", "plate", "gate", "clipping", "reduction", "solver",
                 "uncertainty", "dev_max_mm", "comment", "description"});
    ParseSections(r, j, &o);
    if (j.contains("parameters")) ParseParameters(r, j["parameters"], false, &o);
  } else if (format == kResultFormat) {
    if (j.contains("configuration")) {
      const ojson& c = j["configuration"];
      r.ExpectObject(c, "configuration");
      ParseSections(r, c, &o);
      if (c.contains("parameters")) ParseParameters(r, c["parameters"], false, &o);
    }
    if (!j.contains("parameters")) r.Fail("parameters", "missing");
    ParseParameters(r, j["parameters"], true, &o);
  } else {
    r.Fail("format", "is \"" + format + "\", expected \"" + kConfigFormat + "\" or \"" +
                         kResultFormat + "\"" +
                         (format == "lpcal-scans/1" ? " (this is a scans file)" : ""));
  }
  const std::string error = o.Check(require_free);
  if (!error.empty()) {
    // Check() lists every problem, each ended by "; ".
    std::string list = error;
    while (!list.empty() && (list.back() == ' ' || list.back() == ';')) list.pop_back();
    r.Fail("", "the configuration cannot be used: " + list);
  }
  return o;
}

CalibrationOptions ReadConfig(const std::string& path) {
  return ParseConfig(ReadJsonFile(path), path);
}

ParamVector ParseParameterValues(const ojson& j, const std::string& name) {
  return ParseConfig(j, name, /*require_free=*/false).values;
}

ParamVector ReadParameterValues(const std::string& path) {
  return ParseParameterValues(ReadJsonFile(path), path);
}

CalibrationValues ReadCalibrationValues(const std::string& path) {
  const ojson j = ReadJsonFile(path);
  CalibrationValues out;
  out.values = ParseParameterValues(j, path);
  auto it = j.find("dev_mm");
  out.dev_mm = it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
  return out;
}

ParameterCovariance ReadCalibrationCovariance(const std::string& path, bool with_plate) {
  const ojson j = ReadJsonFile(path);
  const Reader r(path);
  ParameterCovariance out;
  if (!j.is_object() || !j.contains("uncertainty")) return out;
  const ojson& u = j["uncertainty"];
  r.ExpectObject(u, "uncertainty");
  if (!u.contains("parameters") || !u.contains("covariance")) return out;
  const ojson& names = u["parameters"];
  const ojson& m = u["covariance"];
  if (!names.is_array()) r.Fail("uncertainty.parameters", "must be an array of names");
  if (!m.is_array() || m.size() != names.size())
    r.Fail("uncertainty.covariance", "must be a square array matching uncertainty.parameters");
  std::vector<int> all, keep;
  for (size_t a = 0; a < names.size(); ++a) {
    const std::string place = "uncertainty.parameters[" + std::to_string(a) + "]";
    const std::string name = r.String(names[a], place);
    const std::optional<int> index = FindParam(name);
    if (!index) r.Fail(place, "\"" + name + "\" is not a parameter");
    const int i = *index;
    all.push_back(i);
    if (i < kPlateOffset || with_plate) keep.push_back(static_cast<int>(a));
  }
  out.matrix.resize(keep.size(), keep.size());
  for (size_t a = 0; a < keep.size(); ++a) {
    const std::string row_place = "uncertainty.covariance[" + std::to_string(keep[a]) + "]";
    const ojson& row = m[keep[a]];
    if (!row.is_array() || row.size() != names.size())
      r.Fail(row_place, "must hold " + std::to_string(names.size()) + " numbers");
    for (size_t b = 0; b < keep.size(); ++b) {
      out.matrix(a, b) = r.Number(row[keep[b]], row_place + "[" + std::to_string(keep[b]) + "]");
    }
    out.params.push_back(all[keep[a]]);
  }
  return out;
}

ojson ConfigToJson(const CalibrationOptions& o) {
  ojson j;
  j["format"] = kConfigFormat;
  ojson params = ojson::object();
  for (int i = 0; i < kNumParams; ++i) {
    params[ParamName(i)] = {{"value", o.values[i]},
                            {"optimize", o.optimize[i]},
                            {"weight", o.weight[i]},
                            {"ri", o.ri[i]},
                            {"unit", ParamTable()[i].unit}};
    if (o.stated_u[i] > 0.0) params[ParamName(i)]["u"] = o.stated_u[i];
    // Left out, cU and cV take the scans' image centre (solver/data_checks.h, AdaptToScans).
    if ((i == kCU || i == kCV) && o.value_left_out[i]) params.erase(ParamName(i));
    const bool auto_start =
        (i >= kHandEyeOffset && i < kHandEyeOffset + kPoseSize &&
         o.hand_eye_start == StartSource::kAuto) ||
        (i >= kPlateOffset && i < kPlateOffset + kPoseSize && o.plate_start == StartSource::kAuto);
    if (auto_start) params[ParamName(i)]["value"] = "auto";
  }
  j["parameters"] = params;
  j["plate"] = {{"length_x_mm", o.plate.length_x},
                {"width_y_mm", o.plate.width_y},
                {"pitch_mm", o.plate.pitch},
                {"radius_mm", o.plate.radius},
                {"depth_mm", o.plate.depth},
                {"central_radius_mm", o.plate.central_radius},
                {"central_depth_mm", o.plate.central_depth},
                {"bow_mm", o.plate.bow_mm}};
  j["gate"] = {{"max_dz_mm", o.gate.max_dz_mm},
               {"max_dzf", o.gate.max_dzf},
               {"max_rejected_fraction", o.gate.max_rejected_fraction}};
  j["clipping"] = {{"first_profiles", o.clip.first_profiles},
                   {"last_profiles", o.clip.last_profiles},
                   {"left_columns", o.clip.left_columns},
                   {"right_columns", o.clip.right_columns}};
  j["reduction"] = {{"dN", o.reduction.dN}, {"dM", o.reduction.dM}};
  j["dev_max_mm"] = o.dev_max_mm;
  j["solver"] = {
      {"method", ToString(o.method)},
      {"blend_schedule_mm", o.lm.blend_schedule_mm},
      {"stage_profile_stride", o.lm.stage_profile_stride},
      {"min_stage_points", o.lm.min_stage_points},
      {"max_stage_points", o.lm.max_stage_points},
      {"blur_schedule_mm", o.lm.blur_schedule_mm},
      {"blur_profile_stride", o.lm.blur_profile_stride},
      {"retry_with_hand_eye_rotation_held", o.lm.retry_with_hand_eye_rotation_held},
      {"fallback_to_auto_start", o.fallback_to_auto_start},
      {"loss", ToString(o.lm.loss)},
      {"final_stage_loss", ToString(o.lm.final_stage_loss)},
      {"final_stage_gated", o.lm.final_stage_gated},
      {"final_stage_residual", ToString(o.lm.final_stage_residual)},
      {"huber_scale_mm", o.lm.huber_scale_mm},
      {"huber_auto_factor", o.lm.huber_auto_factor},
      {"huber_min_scale_mm", o.lm.huber_min_scale_mm},
      {"cauchy_scale_mm", o.lm.cauchy_scale_mm},
      {"cauchy_auto_factor", o.lm.cauchy_auto_factor},
      {"max_iterations_per_stage", o.lm.max_iterations_per_stage},
      {"function_tolerance", o.lm.function_tolerance},
      {"final_step_tolerance_std", o.lm.final_step_tolerance_std},
      {"parameter_tolerance", o.lm.parameter_tolerance},
      {"gradient_tolerance", o.lm.gradient_tolerance},
      {"early_stage_function_tolerance", o.lm.early_stage_function_tolerance},
      {"stage_before_final_function_tolerance", o.lm.stage_before_final_function_tolerance},
      {"coarse_stage_function_tolerance", o.lm.coarse_stage_function_tolerance},
      {"linear_solver", ToString(o.lm.linear_solver)},
      {"threads", o.lm.threads},
      {"dev_every_iteration", o.lm.dev_every_iteration},
      {"compress_jacobian", o.lm.compress_jacobian},
      {"pitch_shift_search", o.lm.pitch_shift_search},
      {"max_pitch_shift_reruns", o.lm.max_pitch_shift_reruns},
      {"gauge_threshold", o.lm.gauge_threshold},
      {"powell",
       {{"max_iterations", o.powell.max_iterations},
        {"dev_tolerance", o.powell.dev_tolerance},
        {"seed", o.powell.seed},
        {"max_dz_mm", o.powell.max_dz_mm},
        {"coarse_blur_mm", o.powell.coarse_blur_mm},
        {"initial_step", o.powell.search.initial_step},
        {"line_tolerance", o.powell.search.line_tolerance},
        {"max_step", o.powell.search.max_step},
        {"sweep_tolerance", o.powell.search.sweep_tolerance},
        {"max_sweeps", o.powell.search.max_sweeps},
        {"max_evaluations", o.powell.search.max_evaluations}}}};
  const UncertaintyOptions& u = o.uncertainty;
  j["uncertainty"] = {{"enabled", u.enabled},
                      {"estimate", ToString(u.estimate)},
                      {"u_robot_mm", u.u_robot_mm},
                      {"u_robot_deg", u.u_robot_deg},
                      {"u_jitter_mm", u.u_jitter_mm},
                      {"robot_model", ToString(u.robot_model)},
                      {"u_plate_pitch_mm", u.u_plate_pitch_mm},
                      {"u_plate_depth_mm", u.u_plate_depth_mm},
                      {"u_plate_flatness_mm", u.u_plate_flatness_mm},
                      {"svd_threshold", u.svd_threshold},
                      {"weak_threshold", u.weak_threshold},
                      {"correlation_threshold", u.correlation_threshold},
                      {"u_u_px", u.u_u_px},
                      {"u_v_px", u.u_v_px}};
  ojson dh = ojson::array();
  for (const DhJoint& joint : u.arm) {
    dh.push_back({joint.a_mm, joint.alpha_deg, joint.d_mm, joint.offset_deg});
  }
  j["uncertainty"]["arm"] = {{"dh", dh},
                             {"u_joint_offset_deg", u.arm_errors.joint_offset_deg},
                             {"u_link_mm", u.arm_errors.link_mm},
                             {"u_twist_deg", u.arm_errors.twist_deg},
                             {"u_joint_noise_deg", u.arm_errors.joint_noise_deg},
                             {"branch_deg", u.arm_branch}};
  return j;
}

}  // namespace lpcal
