#include "io/monte_carlo_io.h"

#include "io/config_io.h"
#include "io/result_io.h"

namespace lpcal {

using ojson = nlohmann::ordered_json;

namespace {

ojson Params(const ParamVector& v, const std::vector<int>& which) {
  ojson j = ojson::object();
  for (int i : which) j[ParamName(i)] = NumberOrNull(v[i]);
  return j;
}

}  // namespace

ojson MonteCarloToJson(const MonteCarloReport& r, const std::string& preset,
                       const std::string& command) {
  const MonteCarloOptions& o = r.options;
  std::vector<int> free;
  for (const MonteCarloParameter& p : r.parameters) free.push_back(p.param);
  ojson j;
  j["format"] = kMonteCarloFormat;
  j["mode"] = ToString(o.mode);
  j["preset"] = preset;
  j["runs"] = o.runs;
  j["converged"] = r.converged;
  j["seed"] = o.simulation.seed;
  j["profiles_per_scan"] = o.simulation.profiles_per_scan;
  j["rotation_spread_deg"] = o.rotation_spread_deg;
  j["translation_spread_mm"] = o.translation_spread_mm;
  j["std_is"] = ToString(o.calibration.uncertainty.estimate);
  ojson params = ojson::object();
  for (const MonteCarloParameter& p : r.parameters) {
    params[ParamName(p.param)] = {{"unit", ParamTable()[p.param].unit},
                                  {"mean", NumberOrNull(p.mean)},
                                  {"mean_error", NumberOrNull(p.mean_error)},
                                  {"spread", NumberOrNull(p.spread)},
                                  {"std_robot", NumberOrNull(p.std_robot)},
                                  {"std_independent", NumberOrNull(p.std_independent)},
                                  {"std_stated", NumberOrNull(p.std_stated)},
                                  {"ratio_robot", NumberOrNull(p.std_robot / p.spread)},
                                  {"ratio_independent", NumberOrNull(p.std_independent / p.spread)},
                                  {"within_3_std", NumberOrNull(p.within_3_std)}};
  }
  j["parameters"] = params;
  ojson names = ojson::array();
  for (int i : free) names.push_back(ParamName(i));
  ojson cov = ojson::array();
  for (const auto& row : r.sample_covariance) {
    ojson jr = ojson::array();
    for (double x : row) jr.push_back(NumberOrNull(x));
    cov.push_back(jr);
  }
  j["sample_covariance"] = {{"parameters", names}, {"matrix", cov}};
  ojson runs = ojson::array();
  for (const MonteCarloRun& run : r.runs) {
    runs.push_back({{"run", run.run},
                    {"seed", run.seed},
                    {"converged", run.converged},
                    {"dev_mm", NumberOrNull(run.dev_mm)},
                    {"values", Params(run.values, free)},
                    {"truth", Params(run.truth, free)},
                    {"std_robot", Params(run.std_robot, free)},
                    {"std_independent", Params(run.std_independent, free)},
                    {"std_stated", Params(run.std_stated, free)}});
  }
  j["run_list"] = runs;
  j["configuration"] = ConfigToJson(o.calibration);
  j["provenance"] = {{"lpcal_version", LpcalVersion()},
                     {"git_revision", LpcalGitRevision()},
                     {"command", command}};
  ojson seconds = ojson::array();
  for (const MonteCarloRun& run : r.runs) seconds.push_back(run.seconds);
  j["timing"] = {{"run_s", seconds}};
  return j;
}

void WriteMonteCarloFile(const MonteCarloReport& report, const std::string& preset,
                         const std::string& command, const std::string& path) {
  WriteJsonFile(MonteCarloToJson(report, preset, command), path);
}

}  // namespace lpcal
