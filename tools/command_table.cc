// The one command table: the usage text and the dispatch of tools/lpcal.cc are both made
// from it (cli_test.sh runs every command it lists).
#include "tools/commands.h"

namespace lpcal {

const std::vector<Command>& CommandTable() {
  static const std::vector<Command> table = {
      {"simulate", "simulate scans of the reference plate (the paper's set-up)", &RunSimulate},
      {"import", "a scans file from a profilometer's profile export and the robot's poses",
       &RunImport},
      {"plan", "predict each parameter's uncertainty from robot poses, before scanning", &RunPlan},
      {"verify", "say whether a calibration still holds, from new scans of the plate", &RunVerify},
      {"calibrate", "calibrate intrinsics, hand-eye and plate pose from scans", &RunCalibrate},
      {"locate", "fit a plate's pose with a finished calibration (is the cell calibrated?)",
       &RunLocate},
      {"report", "the calibration report (HTML) and the cloud coloured by deviation", &RunReport},
      {"reconstruct", "apply a calibration: every detected point into a PLY cloud",
       &RunReconstruct},
      {"bench", "Powell (the paper's method) against LM, Figure 10; --single: time one run",
       &RunBench},
      {"montecarlo", "check the reported uncertainty against many simulated calibrations",
       &RunMonteCarloCommand},
      {"init-config", "write a configuration with every default (the paper's Table A1)",
       &RunInitConfig},
      {"compare", "parameter differences between two calibrations (or against a truth)",
       &RunCompare},
  };
  return table;
}

std::string UsageText() {
  std::string s =
      "usage: lpcal <command> [flags]      (lpcal <command> --help for its flags)\n\n"
      "commands:\n";
  for (const Command& c : CommandTable()) {
    std::string name = c.name;
    name.resize(std::max<size_t>(name.size() + 1, 13), ' ');
    s += "  " + name + c.help + "\n";
  }
  s += "\nexit codes: 0 ok, 1 the calibration did not converge, 2 bad input or usage,\n"
       "            130 interrupted (Ctrl-C: nothing written)\n";
  return s;
}

const Command* FindCommand(const std::string& name) {
  for (const Command& c : CommandTable()) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

}  // namespace lpcal
