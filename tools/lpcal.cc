// lpcal: one-step intrinsic + hand-eye calibration of a robot-mounted laser profilometer.
#include <glog/logging.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "io/input_error.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace {

const char kUsage[] =
    "usage: lpcal <command> [flags]      (lpcal <command> --help for its flags)\n\n"
    "commands:\n"
    "  simulate     simulate scans of the reference plate (the paper's set-up)\n"
    "  calibrate    calibrate intrinsics, hand-eye and plate pose from scans\n"
    "  locate       fit a plate's pose with a finished calibration (is the cell calibrated?)\n"
    "  report       the calibration report (HTML) and the cloud coloured by deviation\n"
    "  reconstruct  apply a calibration: every detected point into a PLY cloud\n"
    "  bench        Powell (the paper's method) against LM, Figure 10; --single: time one run\n"
    "  montecarlo   check the reported uncertainty against many simulated calibrations\n"
    "  init-config  write a configuration with every default (the paper's Table A1)\n"
    "  compare      parameter differences between two calibrations (or against a truth)\n\n"
    "exit codes: 0 ok, 1 the calibration did not converge, 2 bad input or usage,\n"
    "            130 interrupted (Ctrl-C: nothing written)\n";

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;  // warnings and above
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("lpcal %s\n", lpcal::LpcalVersionString());
    return 0;
  }
  const std::string command = argv[1];
  try {
    if (command == "simulate") return lpcal::RunSimulate(argc - 2, argv + 2);
    if (command == "calibrate") return lpcal::RunCalibrate(argc - 2, argv + 2);
    if (command == "reconstruct") return lpcal::RunReconstruct(argc - 2, argv + 2);
    if (command == "bench") return lpcal::RunBench(argc - 2, argv + 2);
    if (command == "report") return lpcal::RunReport(argc - 2, argv + 2);
    if (command == "locate") return lpcal::RunLocate(argc - 2, argv + 2);
    if (command == "montecarlo") return lpcal::RunMonteCarloCommand(argc - 2, argv + 2);
    if (command == "init-config") return lpcal::RunInitConfig(argc - 2, argv + 2);
    if (command == "compare") return lpcal::RunCompare(argc - 2, argv + 2);
    std::fprintf(stderr, "lpcal: unknown command '%s'\n\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const lpcal::UsageError& e) {
    std::fprintf(stderr, "lpcal %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const lpcal::InputError& e) {
    std::fprintf(stderr, "lpcal %s: error: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "lpcal %s: error: out of memory\n", command.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lpcal %s: error: %s\n", command.c_str(), e.what());
    return 2;
  }
}
