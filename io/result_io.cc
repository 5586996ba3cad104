#include "io/result_io.h"

#include <cmath>

#include "io/atomic_file.h"
#include "io/config_io.h"

#ifndef LPCAL_VERSION
#define LPCAL_VERSION "unknown"
#endif
#ifndef LPCAL_GIT_REVISION
#define LPCAL_GIT_REVISION "unknown"
#endif

namespace lpcal {

using ojson = nlohmann::ordered_json;

const char* LpcalVersion() { return LPCAL_VERSION; }
const char* LpcalGitRevision() { return LPCAL_GIT_REVISION; }

ojson NumberOrNull(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

namespace {

// The contract's parameters object: every parameter's value, std (not estimated yet),
// optimized flag and unit, plus its initial value when given.
ojson ParametersJson(const ParamVector& values, const ParamFlags& optimized,
                     const ParamVector* initial) {
  ojson params = ojson::object();
  for (int i = 0; i < kNumParams; ++i) {
    ojson p = {{"value", values[i]}, {"std", nullptr}, {"optimized", optimized[i]}};
    if (initial) p["initial"] = (*initial)[i];
    p["unit"] = ParamTable()[i].unit;
    params[ParamName(i)] = p;
  }
  return params;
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
  j["parameters"] = ParametersJson(r.values, r.optimized, &r.initial);
  j["points"] = {{"in_data", r.points_in_data},        {"used", r.points_used},
                 {"accepted", r.points_accepted},      {"rejected", r.points_rejected},
                 {"gate_mm", NumberOrNull(r.gate_mm)}, {"profiles_used", r.profiles_used}};
  ojson stages = ojson::array();
  for (const StageRecord& s : r.stages) {
    stages.push_back({{"blend_mm", s.blend_mm},
                      {"blur_mm", s.blur_mm},
                      {"extrinsics_only", s.extrinsics_only},
                      {"huber_scale_mm", s.huber_scale_mm},
                      {"profile_stride", s.profile_stride},
                      {"gate_mm", s.gate_mm},
                      {"iterations", s.iterations},
                      {"termination", s.termination},
                      {"message", s.message},
                      {"evaluations", s.evaluations},
                      {"dev_mm", NumberOrNull(s.dev_mm)}});
  }
  j["solver"] = {{"method", r.method},
                 {"iterations", r.iterations},
                 {"evaluations", r.evaluations},
                 {"jacobian_evaluations", r.jacobian_evaluations},
                 {"stages", stages}};
  ojson history = ojson::array();
  for (const IterationRecord& h : r.history) {
    history.push_back({{"method", h.method},
                       {"stage", h.stage},
                       {"iteration", h.iteration},
                       {"blend_mm", h.blend_mm},
                       {"blur_mm", h.blur_mm},
                       {"cost", h.cost},
                       {"dev_mm", NumberOrNull(h.dev_mm)},
                       {"evaluations", h.evaluations}});
  }
  j["history"] = history;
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
                 {"stages", stage_times},
                 {"solve_s", r.seconds_solve},
                 {"total_s", r.seconds_total},
                 {"iteration_end_s", per_iteration}};
  return j;
}

void WriteJsonFile(const ojson& j, const std::string& path) {
  const std::string text = j.dump(2) + "\n";
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace lpcal
