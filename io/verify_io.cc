#include "io/verify_io.h"

#include <cmath>

#include "io/json_file.h"
#include "io/json_reader.h"

namespace lpcal {

namespace {

using ojson = nlohmann::ordered_json;

ojson PoseObject(const std::array<double, 6>& x) {
  ojson j = ojson::object();
  for (int k = 0; k < kPoseSize; ++k) j[ParamName(kPlateOffset + k)] = NumberOrNull(x[k]);
  return j;
}

void ReadPose(const JsonReader& r, const ojson& parent, const char* key, const std::string& place,
              std::array<double, 6>* out) {
  const std::string at = JsonReader::Join(place, key);
  const ojson& j = r.ExpectObject(r.Required(parent, key, place), at);
  for (int k = 0; k < kPoseSize; ++k) {
    const char* name = ParamName(kPlateOffset + k);
    (*out)[k] = r.NumberOrNull(r.Required(j, name, at), JsonReader::Join(at, name));
  }
}

std::vector<std::string> Strings(const JsonReader& r, const ojson& j, const std::string& place) {
  std::vector<std::string> out;
  const ojson& a = r.ExpectArray(j, place);
  for (size_t k = 0; k < a.size(); ++k) {
    out.push_back(r.String(a[k], place + "[" + std::to_string(k) + "]"));
  }
  return out;
}

ojson TestObject(const ParameterTest& t) {
  std::vector<std::string> names;
  for (int i : t.params) names.push_back(ParamName(i));
  return {{"parameters", names},
          {"dof", t.dof},
          {"d2", NumberOrNull(t.d2)},
          {"threshold", NumberOrNull(t.threshold)},
          {"p_value", NumberOrNull(t.p_value)},
          {"passed", t.passed}};
}

ParameterTest ReadTest(const JsonReader& r, const ojson& parent, const char* key,
                       const std::string& place) {
  const std::string at = JsonReader::Join(place, key);
  const ojson& j = r.ExpectObject(r.Required(parent, key, place), at);
  ParameterTest t;
  const std::string names = JsonReader::Join(at, "parameters");
  const ojson& a = r.ExpectArray(r.Required(j, "parameters", at), names);
  for (size_t k = 0; k < a.size(); ++k)
    t.params.push_back(r.Param(a[k], names + "[" + std::to_string(k) + "]"));
  t.dof = r.Integer(r.Required(j, "dof", at), JsonReader::Join(at, "dof"));
  t.d2 = r.NumberOrNull(r.Required(j, "d2", at), JsonReader::Join(at, "d2"));
  t.threshold = r.NumberOrNull(r.Required(j, "threshold", at), JsonReader::Join(at, "threshold"));
  t.p_value = r.NumberOrNull(r.Required(j, "p_value", at), JsonReader::Join(at, "p_value"));
  t.passed = r.Bool(r.Required(j, "passed", at), JsonReader::Join(at, "passed"));
  return t;
}

// Where x is a number (not NaN): the parameters tested.
ParamFlags Tested(const ParamVector& x) {
  ParamFlags f{};
  for (int i = 0; i < kNumParams; ++i) f[i] = !std::isnan(x[i]);
  return f;
}

}  // namespace

VerifyRecord RecordOfVerify(const VerifyResult& v, double calibration_dev_mm) {
  VerifyRecord r;
  r.holds = v.holds;
  r.cause = v.cause;
  r.false_alarm = v.false_alarm;
  r.dev_mm = v.located.fit.dev_mm;
  r.calibration_dev_mm = calibration_dev_mm;
  r.sigma_v_px = v.sigma_v_px;
  r.sigma_v_measured = v.sigma_v_measured;
  r.alpha_consistency = v.alpha_consistency;
  r.points = v.points;
  r.statistic_mm2 = v.statistic_mm2;
  r.expected_mm2 = v.expected_mm2;
  r.threshold_mm2 = v.threshold_mm2;
  r.p_value = v.p_value;
  r.consistent = v.consistent;
  for (const ScanCheck& c : v.scans) {
    r.scans.push_back(
        {c.id, c.points, c.statistic_mm2, c.expected_mm2, c.threshold_mm2, c.mean_mm, c.disagrees});
  }
  r.parameters = v.parameters;
  r.hand_eye = v.hand_eye;
  r.intrinsics = v.intrinsics;
  r.parameter_shift = v.parameter_shift;
  r.parameter_shift_std = v.parameter_shift_std;
  r.plate_tested = v.plate_tested;
  r.plate_in_place = v.plate_in_place;
  for (int k = 0; k < kPoseSize; ++k) r.plate_located[k] = v.located.fit.values[kPlateOffset + k];
  r.plate_shift = v.plate_shift;
  r.plate_shift_std = v.plate_shift_std;
  r.plate_d2 = v.plate_d2;
  r.plate_threshold = v.plate_threshold;
  r.plate_p_value = v.plate_p_value;
  r.reasons = v.reasons;
  r.warnings = v.warnings;
  return r;
}

void WriteVerifyFile(const VerifyRecord& r, const std::string& path) {
  ojson scans = ojson::array();
  for (const VerifyRecord::Scan& s : r.scans) {
    scans.push_back({{"id", s.id},
                     {"points", s.points},
                     {"statistic_mm2", NumberOrNull(s.statistic_mm2)},
                     {"expected_mm2", NumberOrNull(s.expected_mm2)},
                     {"threshold_mm2", NumberOrNull(s.threshold_mm2)},
                     {"mean_mm", NumberOrNull(s.mean_mm)},
                     {"disagrees", s.disagrees}});
  }
  ojson j = {{"format", kVerifyFormat},
             {"holds", r.holds},
             {"likely_cause", ToString(r.cause)},
             {"false_alarm", r.false_alarm},
             {"reasons", r.reasons},
             {"calibration", {{"file", r.calibration_path}, {"sha256", r.calibration_sha256}}},
             {"scans_file", r.scans_path},
             {"dev_mm", NumberOrNull(r.dev_mm)},
             {"calibration_dev_mm", NumberOrNull(r.calibration_dev_mm)},
             {"detection_std_px", NumberOrNull(r.sigma_v_px)},
             {"detection_std_measured", r.sigma_v_measured},
             {"consistency",
              {{"consistent", r.consistent},
               {"false_alarm", r.alpha_consistency},
               {"points", r.points},
               {"statistic_mm2", NumberOrNull(r.statistic_mm2)},
               {"expected_mm2", NumberOrNull(r.expected_mm2)},
               {"threshold_mm2", NumberOrNull(r.threshold_mm2)},
               {"p_value", NumberOrNull(r.p_value)},
               {"scans", scans}}},
             {"parameters",
              {{"all", TestObject(r.parameters)},
               {"hand_eye", TestObject(r.hand_eye)},
               {"intrinsics", TestObject(r.intrinsics)},
               {"shift", ParamNumbersJson(r.parameter_shift, Tested(r.parameter_shift))},
               {"shift_std", ParamNumbersJson(r.parameter_shift_std, Tested(r.parameter_shift))}}},
             {"plate",
              {{"tested", r.plate_tested},
               {"in_place", r.plate_in_place},
               {"located", PoseObject(r.plate_located)},
               {"shift", PoseObject(r.plate_shift)},
               {"shift_std", PoseObject(r.plate_shift_std)},
               {"d2", NumberOrNull(r.plate_d2)},
               {"threshold", NumberOrNull(r.plate_threshold)},
               {"p_value", NumberOrNull(r.plate_p_value)}}},
             {"warnings", r.warnings}};
  WriteJsonFile(j, path);
}

VerifyRecord ReadVerifyFile(const std::string& path) {
  const ojson j = ReadJsonFile(path);
  const JsonReader r(path);
  r.ExpectObject(j, "");
  VerifyRecord v;
  r.ExpectFormat(j, kVerifyFormat);
  v.holds = r.Bool(r.Required(j, "holds", ""), "holds");
  v.cause = r.Choice(r.Required(j, "likely_cause", ""), "likely_cause", LikelyCause::kNone);
  v.false_alarm = r.Number(r.Required(j, "false_alarm", ""), "false_alarm");
  v.reasons = Strings(r, r.Required(j, "reasons", ""), "reasons");
  if (const ojson* c = JsonReader::Find(j, "calibration")) {
    r.ExpectObject(*c, "calibration");
    v.calibration_path = r.String(r.Required(*c, "file", "calibration"), "calibration.file");
    v.calibration_sha256 = r.String(r.Required(*c, "sha256", "calibration"), "calibration.sha256");
  }
  if (const ojson* s = JsonReader::Find(j, "scans_file")) v.scans_path = r.String(*s, "scans_file");
  v.dev_mm = r.NumberOrNull(r.Required(j, "dev_mm", ""), "dev_mm");
  if (const ojson* x = JsonReader::Find(j, "calibration_dev_mm"))
    v.calibration_dev_mm = r.NumberOrNull(*x, "calibration_dev_mm");
  if (const ojson* x = JsonReader::Find(j, "detection_std_px"))
    v.sigma_v_px = r.NumberOrNull(*x, "detection_std_px");
  if (const ojson* x = JsonReader::Find(j, "detection_std_measured"))
    v.sigma_v_measured = r.Bool(*x, "detection_std_measured");
  const ojson& c = r.ExpectObject(r.Required(j, "consistency", ""), "consistency");
  auto num = [&](const ojson& o, const char* key, const std::string& place) {
    return r.NumberOrNull(r.Required(o, key, place), JsonReader::Join(place, key));
  };
  v.consistent = r.Bool(r.Required(c, "consistent", "consistency"), "consistency.consistent");
  v.alpha_consistency = num(c, "false_alarm", "consistency");
  v.statistic_mm2 = num(c, "statistic_mm2", "consistency");
  v.expected_mm2 = num(c, "expected_mm2", "consistency");
  v.threshold_mm2 = num(c, "threshold_mm2", "consistency");
  v.p_value = num(c, "p_value", "consistency");
  const double points = num(c, "points", "consistency");
  if (!(points >= 0.0)) r.Fail("consistency.points", "must be a count");
  v.points = static_cast<size_t>(points);
  const ojson& scans = r.ExpectArray(r.Required(c, "scans", "consistency"), "consistency.scans");
  for (size_t k = 0; k < scans.size(); ++k) {
    const std::string at = "consistency.scans[" + std::to_string(k) + "]";
    const ojson& s = r.ExpectObject(scans[k], at);
    VerifyRecord::Scan out;
    out.id = r.String(r.Required(s, "id", at), at + ".id");
    const double n = num(s, "points", at);
    if (!(n >= 0.0)) r.Fail(at + ".points", "must be a count");
    out.points = static_cast<size_t>(n);
    out.statistic_mm2 = num(s, "statistic_mm2", at);
    out.expected_mm2 = num(s, "expected_mm2", at);
    out.threshold_mm2 = num(s, "threshold_mm2", at);
    out.mean_mm = num(s, "mean_mm", at);
    out.disagrees = r.Bool(r.Required(s, "disagrees", at), at + ".disagrees");
    v.scans.push_back(std::move(out));
  }
  const ojson& t = r.ExpectObject(r.Required(j, "parameters", ""), "parameters");
  v.parameters = ReadTest(r, t, "all", "parameters");
  v.hand_eye = ReadTest(r, t, "hand_eye", "parameters");
  v.intrinsics = ReadTest(r, t, "intrinsics", "parameters");
  v.parameter_shift = r.ParamNumbers(r.Required(t, "shift", "parameters"), "parameters.shift");
  v.parameter_shift_std =
      r.ParamNumbers(r.Required(t, "shift_std", "parameters"), "parameters.shift_std");
  const ojson& p = r.ExpectObject(r.Required(j, "plate", ""), "plate");
  v.plate_tested = r.Bool(r.Required(p, "tested", "plate"), "plate.tested");
  v.plate_in_place = r.Bool(r.Required(p, "in_place", "plate"), "plate.in_place");
  ReadPose(r, p, "located", "plate", &v.plate_located);
  ReadPose(r, p, "shift", "plate", &v.plate_shift);
  ReadPose(r, p, "shift_std", "plate", &v.plate_shift_std);
  v.plate_d2 = num(p, "d2", "plate");
  v.plate_threshold = num(p, "threshold", "plate");
  v.plate_p_value = num(p, "p_value", "plate");
  if (const ojson* w = JsonReader::Find(j, "warnings")) v.warnings = Strings(r, *w, "warnings");
  return v;
}

}  // namespace lpcal
