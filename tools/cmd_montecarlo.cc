#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

#include "io/config_io.h"
#include "io/monte_carlo_io.h"
#include "io/result_io.h"
#include "solver/monte_carlo.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

int RunMonteCarloCommand(int argc, char** argv) {
  Args args(
      "montecarlo",
      "Checks the uncertainty that calibrations report against the spread of many\n"
      "calibrations of simulated data (solver/monte_carlo.h):\n"
      "  noise     re-simulated noise realizations (the paper's Figure 12)\n"
      "  starts    one simulation from randomized initial values (Table 1)\n"
      "  hand-eye  re-simulated set-ups with the hand-eye pose changed (Table 2)\n"
      "  stated    one simulation, the fixed values with a stated u drawn N(value, u)\n"
      "In every mode a fixed parameter with a stated u (--u, or \"u\" in --config) is\n"
      "drawn so in each run, and the reported std counts it.\n"
      "Prints, per free parameter, the spread beside the reported std (robot and\n"
      "independent estimates); writes every run (lpcal-montecarlo/1).",
      {{"mode", "NAME", "noise | starts | hand-eye | stated", "noise"},
       {"preset", "NAME", "paper | cnc | detection-only", "paper"},
       {"profiles", "N", "profiles per scan (426 = the paper's full density)", "40"},
       {"runs", "N", "calibrations", "20"},
       {"seed", "N", "the first run's simulation seed (run r: seed + r)", "1"},
       {"config", "FILE", "configuration (default: the one lpcal simulate writes)", ""},
       {"rotation-spread", "DEG", "starts, hand-eye: U(+-DEG) on the hand-eye rotations", "5"},
       {"translation-spread", "MM", "starts, hand-eye: U(+-MM) on its translations", "7.5"},
       {"u", "NAME=U,...",
        "stated standard uncertainties of fixed parameters (e.g. cU=1.0: px), on top of the "
        "configuration's",
        ""},
       {"threads", "N", "threads per calibration (0: all cores)", "0"},
       {"out", "FILE", "report (lpcal-montecarlo/1)", ""}});
  if (!args.Parse(argc, argv)) return 0;
  const std::string out_path = args.Required("out");
  MonteCarloOptions o;
  o.mode = ParseChoice("--mode", args.Get("mode"), o.mode);
  try {
    o.simulation = PresetOptions(args.Get("preset"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--preset: ") + e.what());
  }
  o.simulation.seed = static_cast<uint64_t>(args.GetInt("seed"));
  o.simulation.profiles_per_scan = args.GetInt("profiles");
  if (o.simulation.profiles_per_scan < 2) throw UsageError("--profiles must be at least 2");
  o.simulation.step_mm = 0.28 * 425.0 / (o.simulation.profiles_per_scan - 1);
  o.simulation.threads = args.GetInt("threads");
  o.runs = args.GetInt("runs");
  o.rotation_spread_deg = args.GetDouble("rotation-spread");
  o.translation_spread_mm = args.GetDouble("translation-spread");
  if (args.Has("config")) {
    RefuseOverwrite(out_path, args.Get("config"));
    o.calibration = ReadConfig(args.Get("config"));
  } else {
    o.calibration_from_simulation = true;  // DEV_max from the first simulation's noise floor
  }
  o.calibration.lm.threads = args.GetInt("threads");
  for (const std::string& item : CommaItems(args.Get("u"))) {
    const size_t eq = item.find('=');
    const std::optional<int> q = FindParam(item.substr(0, std::min(eq, item.size())));
    char* end = nullptr;
    const double u = eq == std::string::npos ? 0.0 : std::strtod(item.c_str() + eq + 1, &end);
    if (!q || eq == std::string::npos || end == item.c_str() + eq + 1 || *end != '\0') {
      throw UsageError("--u: \"" + item + "\" is not NAME=U with NAME a parameter and U a number");
    }
    o.calibration.stated_u[*q] = u;
  }
  const std::string error = o.Check();
  if (!error.empty()) throw UsageError(error);

  const InterruptGuard interrupt;
  std::fprintf(stderr, "montecarlo: %d runs, mode %s, preset %s, %d profiles per scan\n", o.runs,
               ToString(o.mode), args.Get("preset").c_str(), o.simulation.profiles_per_scan);
  MonteCarloReport report;
  try {
    report = RunMonteCarlo(o, [&](const MonteCarloRun& run) {
      std::fprintf(stderr, "run %3d  seed %llu  %s  DEV %.5f mm  %.1f s\n", run.run,
                   static_cast<unsigned long long>(run.seed),
                   run.converged ? "converged    " : "NOT converged", run.dev_mm, run.seconds);
      if (interrupt.flag()->load()) throw std::runtime_error("interrupted");
    });
  } catch (const std::runtime_error& e) {
    if (!interrupt.flag()->load()) throw;
    std::fprintf(stderr, "lpcal montecarlo: interrupted; nothing written\n");
    return kExitInterrupted;
  }
  WriteMonteCarloFile(report, args.Get("preset"), CommandLine("montecarlo", argc, argv), out_path);

  std::printf("%d of %d runs converged; std reported (median over runs) against the spread\n",
              report.converged, o.runs);
  std::printf("%-7s %-4s %13s %11s %11s %7s %11s %7s %11s %7s %8s\n", "param", "unit", "mean",
              "spread", "std robot", "ratio", "std indep", "ratio", "std stated", "ratio",
              "|e|<3std");
  for (const MonteCarloParameter& p : report.parameters) {
    std::printf("%-7s %-4s %13.6f %11.3g %11.3g %7.2f %11.3g %7.2f %11.3g %7.2f %7.0f%%\n",
                ParamName(p.param), ParamTable()[p.param].unit, p.mean, p.spread, p.std_robot,
                p.std_robot / p.spread, p.std_independent, p.std_independent / p.spread,
                p.std_stated, p.std_stated / p.spread, 100.0 * p.within_3_std);
  }
  if (o.mode == MonteCarloMode::kStarts) {
    std::printf(
        "(mode starts: one data set, so the spread is the solver's dependence on its start, "
        "not the parameters' uncertainty; the ratios say how small it is beside the std)\n");
  }
  if (o.mode == MonteCarloMode::kStated) {
    std::printf(
        "(mode stated: one data set, so the spread is the stated uncertainties' part alone: "
        "compare it with std stated)\n");
  }
  std::printf("wrote %s\n", out_path.c_str());
  return report.converged == o.runs ? 0 : 1;
}

}  // namespace lpcal
