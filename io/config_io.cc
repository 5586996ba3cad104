#include "io/config_io.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "io/input_error.h"

namespace lpcal {

namespace {

using ojson = nlohmann::ordered_json;

std::string TypeName(const ojson& v) { return v.type_name(); }

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void Fail(const std::string& place, const std::string& what) const {
    throw InputError(name_, place, what);
  }

  void ExpectObject(const ojson& j, const std::string& place) const {
    if (!j.is_object()) Fail(place, "must be an object, is " + TypeName(j));
  }

  // Every key of j must be in `known`.
  void KnownKeys(const ojson& j, const std::string& place,
                 const std::set<std::string>& known) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!known.count(it.key())) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(place.empty() ? it.key() : place + "." + it.key(),
             "unknown key (known here: " + list + ")");
      }
    }
  }

  double Number(const ojson& j, const std::string& place) const {
    if (!j.is_number()) Fail(place, "must be a number, is " + TypeName(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(place, "must be finite");
    return v;
  }

  int Integer(const ojson& j, const std::string& place) const {
    if (!j.is_number_integer()) Fail(place, "must be a whole number, is " + TypeName(j));
    const long long v = j.get<long long>();
    if (v < -1000000000LL || v > 1000000000LL) Fail(place, "is out of range");
    return static_cast<int>(v);
  }

  bool Bool(const ojson& j, const std::string& place) const {
    if (!j.is_boolean()) Fail(place, "must be true or false, is " + TypeName(j));
    return j.get<bool>();
  }

  std::string String(const ojson& j, const std::string& place) const {
    if (!j.is_string()) Fail(place, "must be a string, is " + TypeName(j));
    return j.get<std::string>();
  }

  template <typename Fn>
  void IfPresent(const ojson& j, const char* key, const std::string& place, Fn fn) const {
    auto it = j.find(key);
    if (it != j.end()) fn(*it, place.empty() ? std::string(key) : place + "." + key);
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

void ParseParameters(const Reader& r, const ojson& params, bool is_result, CalibrationOptions* o) {
  r.ExpectObject(params, "parameters");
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
      continue;
    }
    r.ExpectObject(p, place);
    if (is_result) {
      r.KnownKeys(p, place,
                  {"value", "std", "optimized", "optimize", "initial", "unit", "weight", "ri",
                   "truth", "error"});
    } else {
      r.KnownKeys(p, place, {"value", "optimize", "weight", "ri", "unit", "comment"});
    }
    if (!p.contains("value")) r.Fail(place, "\"value\" is missing");
    o->values[i] = r.Number(p["value"], place + ".value");
    r.IfPresent(p, "optimize", place,
                [&](const ojson& v, const std::string& pl) { o->optimize[i] = r.Bool(v, pl); });
    if (is_result) {
      r.IfPresent(p, "optimized", place,
                  [&](const ojson& v, const std::string& pl) { o->optimize[i] = r.Bool(v, pl); });
    }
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
}

void ParseSections(const Reader& r, const ojson& j, CalibrationOptions* o) {
  r.IfPresent(j, "plate", "", [&](const ojson& s, const std::string& pl) {
    r.ExpectObject(s, pl);
    r.KnownKeys(s, pl,
                {"length_x_mm", "width_y_mm", "pitch_mm", "radius_mm", "depth_mm",
                 "central_radius_mm", "central_depth_mm"});
    PlateGeometry& g = o->plate;
    r.IfPresent(s, "length_x_mm", pl,
                [&](const ojson& v, const std::string& p) { g.length_x = r.Number(v, p); });
    r.IfPresent(s, "width_y_mm", pl,
                [&](const ojson& v, const std::string& p) { g.width_y = r.Number(v, p); });
    r.IfPresent(s, "pitch_mm", pl,
                [&](const ojson& v, const std::string& p) { g.pitch = r.Number(v, p); });
    r.IfPresent(s, "radius_mm", pl,
                [&](const ojson& v, const std::string& p) { g.radius = r.Number(v, p); });
    r.IfPresent(s, "depth_mm", pl,
                [&](const ojson& v, const std::string& p) { g.depth = r.Number(v, p); });
    r.IfPresent(s, "central_radius_mm", pl,
                [&](const ojson& v, const std::string& p) { g.central_radius = r.Number(v, p); });
    r.IfPresent(s, "central_depth_mm", pl,
                [&](const ojson& v, const std::string& p) { g.central_depth = r.Number(v, p); });
  });
  r.IfPresent(j, "gate", "", [&](const ojson& s, const std::string& pl) {
    r.ExpectObject(s, pl);
    r.KnownKeys(s, pl, {"max_dz_mm", "max_dzf"});
    r.IfPresent(s, "max_dz_mm", pl,
                [&](const ojson& v, const std::string& p) { o->gate.max_dz_mm = r.Number(v, p); });
    r.IfPresent(s, "max_dzf", pl,
                [&](const ojson& v, const std::string& p) { o->gate.max_dzf = r.Number(v, p); });
  });
  r.IfPresent(j, "clipping", "", [&](const ojson& s, const std::string& pl) {
    r.ExpectObject(s, pl);
    r.KnownKeys(s, pl, {"first_profiles", "last_profiles", "left_columns", "right_columns"});
    r.IfPresent(s, "first_profiles", pl, [&](const ojson& v, const std::string& p) {
      o->clip.first_profiles = r.Integer(v, p);
    });
    r.IfPresent(s, "last_profiles", pl, [&](const ojson& v, const std::string& p) {
      o->clip.last_profiles = r.Integer(v, p);
    });
    r.IfPresent(s, "left_columns", pl, [&](const ojson& v, const std::string& p) {
      o->clip.left_columns = r.Integer(v, p);
    });
    r.IfPresent(s, "right_columns", pl, [&](const ojson& v, const std::string& p) {
      o->clip.right_columns = r.Integer(v, p);
    });
  });
  r.IfPresent(j, "reduction", "", [&](const ojson& s, const std::string& pl) {
    r.ExpectObject(s, pl);
    r.KnownKeys(s, pl, {"dN", "dM"});
    r.IfPresent(s, "dN", pl,
                [&](const ojson& v, const std::string& p) { o->reduction.dN = r.Integer(v, p); });
    r.IfPresent(s, "dM", pl,
                [&](const ojson& v, const std::string& p) { o->reduction.dM = r.Integer(v, p); });
  });
  r.IfPresent(j, "dev_max_mm", "",
              [&](const ojson& v, const std::string& p) { o->dev_max_mm = r.Number(v, p); });
  r.IfPresent(j, "solver", "", [&](const ojson& s, const std::string& pl) {
    r.ExpectObject(s, pl);
    r.KnownKeys(
        s, pl,
        {"method", "blend_schedule_mm", "loss", "huber_scale_mm", "huber_auto_factor",
         "huber_min_scale_mm", "max_iterations_per_stage", "function_tolerance",
         "parameter_tolerance", "gradient_tolerance", "early_stage_function_tolerance", "threads",
         "dev_every_iteration", "linear_solver", "stage_profile_stride", "blur_schedule_mm",
         "blur_profile_stride", "coarse_stage_function_tolerance", "final_stage_gated"});
    LmOptions& lm = o->lm;
    r.IfPresent(s, "method", pl,
                [&](const ojson& v, const std::string& p) { o->method = r.String(v, p); });
    r.IfPresent(s, "blend_schedule_mm", pl, [&](const ojson& v, const std::string& p) {
      if (!v.is_array()) r.Fail(p, "must be an array of widths in mm");
      lm.blend_schedule_mm.clear();
      for (size_t k = 0; k < v.size(); ++k) {
        lm.blend_schedule_mm.push_back(r.Number(v[k], p + "[" + std::to_string(k) + "]"));
      }
    });
    r.IfPresent(s, "stage_profile_stride", pl, [&](const ojson& v, const std::string& p) {
      if (!v.is_array()) r.Fail(p, "must be an array of whole numbers");
      lm.stage_profile_stride.clear();
      for (size_t k = 0; k < v.size(); ++k) {
        lm.stage_profile_stride.push_back(r.Integer(v[k], p + "[" + std::to_string(k) + "]"));
      }
    });
    r.IfPresent(s, "loss", pl,
                [&](const ojson& v, const std::string& p) { lm.loss = r.String(v, p); });
    r.IfPresent(s, "huber_scale_mm", pl,
                [&](const ojson& v, const std::string& p) { lm.huber_scale_mm = r.Number(v, p); });
    r.IfPresent(s, "huber_auto_factor", pl, [&](const ojson& v, const std::string& p) {
      lm.huber_auto_factor = r.Number(v, p);
    });
    r.IfPresent(s, "huber_min_scale_mm", pl, [&](const ojson& v, const std::string& p) {
      lm.huber_min_scale_mm = r.Number(v, p);
    });
    r.IfPresent(s, "max_iterations_per_stage", pl, [&](const ojson& v, const std::string& p) {
      lm.max_iterations_per_stage = r.Integer(v, p);
    });
    r.IfPresent(s, "function_tolerance", pl, [&](const ojson& v, const std::string& p) {
      lm.function_tolerance = r.Number(v, p);
    });
    r.IfPresent(s, "parameter_tolerance", pl, [&](const ojson& v, const std::string& p) {
      lm.parameter_tolerance = r.Number(v, p);
    });
    r.IfPresent(s, "gradient_tolerance", pl, [&](const ojson& v, const std::string& p) {
      lm.gradient_tolerance = r.Number(v, p);
    });
    r.IfPresent(s, "early_stage_function_tolerance", pl, [&](const ojson& v, const std::string& p) {
      lm.early_stage_function_tolerance = r.Number(v, p);
    });
    r.IfPresent(s, "blur_schedule_mm", pl, [&](const ojson& v, const std::string& p) {
      if (!v.is_array()) r.Fail(p, "must be an array of half-widths in mm");
      lm.blur_schedule_mm.clear();
      for (size_t k = 0; k < v.size(); ++k) {
        lm.blur_schedule_mm.push_back(r.Number(v[k], p + "[" + std::to_string(k) + "]"));
      }
    });
    r.IfPresent(s, "coarse_stage_function_tolerance", pl,
                [&](const ojson& v, const std::string& p) {
                  lm.coarse_stage_function_tolerance = r.Number(v, p);
                });
    r.IfPresent(s, "final_stage_gated", pl,
                [&](const ojson& v, const std::string& p) { lm.final_stage_gated = r.Bool(v, p); });
    r.IfPresent(s, "blur_profile_stride", pl, [&](const ojson& v, const std::string& p) {
      lm.blur_profile_stride = r.Integer(v, p);
    });
    r.IfPresent(s, "linear_solver", pl,
                [&](const ojson& v, const std::string& p) { lm.linear_solver = r.String(v, p); });
    r.IfPresent(s, "threads", pl,
                [&](const ojson& v, const std::string& p) { lm.threads = r.Integer(v, p); });
    r.IfPresent(s, "dev_every_iteration", pl, [&](const ojson& v, const std::string& p) {
      lm.dev_every_iteration = r.Bool(v, p);
    });
  });
}

}  // namespace

ojson ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "", std::string("cannot be opened (") + std::strerror(errno) + ")");
  try {
    return ojson::parse(in);
  } catch (const ojson::parse_error& e) {
    std::string what = e.what();
    const size_t p = what.find("parse error");
    if (p != std::string::npos) what = what.substr(p);
    throw InputError(path, "", "not valid JSON: " + what);
  }
}

CalibrationOptions ParseConfig(const ojson& j, const std::string& name) {
  const Reader r(name);
  r.ExpectObject(j, "");
  if (!j.contains("format"))
    r.Fail("format", std::string("missing (expected \"") + kConfigFormat + "\")");
  const std::string format = r.String(j["format"], "format");
  CalibrationOptions o;
  if (format == kConfigFormat) {
    r.KnownKeys(j, "",
                {"format", "parameters", "plate", "gate", "clipping", "reduction", "solver",
                 "dev_max_mm", "comment", "description"});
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
  const std::string error = o.Check();
  if (!error.empty()) r.Fail("", "the configuration cannot be used: " + error);
  return o;
}

CalibrationOptions ReadConfig(const std::string& path) {
  return ParseConfig(ReadJsonFile(path), path);
}

ParamVector ReadParameterValues(const std::string& path) { return ReadConfig(path).values; }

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
  }
  j["parameters"] = params;
  j["plate"] = {{"length_x_mm", o.plate.length_x},
                {"width_y_mm", o.plate.width_y},
                {"pitch_mm", o.plate.pitch},
                {"radius_mm", o.plate.radius},
                {"depth_mm", o.plate.depth},
                {"central_radius_mm", o.plate.central_radius},
                {"central_depth_mm", o.plate.central_depth}};
  j["gate"] = {{"max_dz_mm", o.gate.max_dz_mm}, {"max_dzf", o.gate.max_dzf}};
  j["clipping"] = {{"first_profiles", o.clip.first_profiles},
                   {"last_profiles", o.clip.last_profiles},
                   {"left_columns", o.clip.left_columns},
                   {"right_columns", o.clip.right_columns}};
  j["reduction"] = {{"dN", o.reduction.dN}, {"dM", o.reduction.dM}};
  j["dev_max_mm"] = o.dev_max_mm;
  j["solver"] = {{"method", o.method},
                 {"blend_schedule_mm", o.lm.blend_schedule_mm},
                 {"stage_profile_stride", o.lm.stage_profile_stride},
                 {"blur_schedule_mm", o.lm.blur_schedule_mm},
                 {"blur_profile_stride", o.lm.blur_profile_stride},
                 {"loss", o.lm.loss},
                 {"final_stage_gated", o.lm.final_stage_gated},
                 {"huber_scale_mm", o.lm.huber_scale_mm},
                 {"huber_auto_factor", o.lm.huber_auto_factor},
                 {"huber_min_scale_mm", o.lm.huber_min_scale_mm},
                 {"max_iterations_per_stage", o.lm.max_iterations_per_stage},
                 {"function_tolerance", o.lm.function_tolerance},
                 {"parameter_tolerance", o.lm.parameter_tolerance},
                 {"gradient_tolerance", o.lm.gradient_tolerance},
                 {"early_stage_function_tolerance", o.lm.early_stage_function_tolerance},
                 {"coarse_stage_function_tolerance", o.lm.coarse_stage_function_tolerance},
                 {"linear_solver", o.lm.linear_solver},
                 {"threads", o.lm.threads},
                 {"dev_every_iteration", o.lm.dev_every_iteration}};
  return j;
}

}  // namespace lpcal
