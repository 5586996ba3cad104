// lpcal's subcommands. Each parses its own flags, calls the library and prints; it returns
// the exit code (0 ok, 1 calibration did not converge, 2 bad input or usage) and lets
// InputError / UsageError propagate to main, which prints them.
#ifndef LPCAL_TOOLS_COMMANDS_H_
#define LPCAL_TOOLS_COMMANDS_H_

#include <atomic>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "io/result_io.h"
#include "model/parameters.h"
#include "model/scan_set.h"
#include "solver/calibrate.h"
#include "tools/args.h"

namespace lpcal {

// One row of the command table (tools/command_table.cc).
struct Command {
  const char* name;
  const char* help;  // one line, for `lpcal --help`
  int (*run)(int argc, char** argv);
};
const std::vector<Command>& CommandTable();
const Command* FindCommand(const std::string& name);  // nullptr if unknown
std::string UsageText();                              // made from the table

int RunSimulate(int argc, char** argv);
int RunCalibrate(int argc, char** argv);
int RunReconstruct(int argc, char** argv);
int RunBench(int argc, char** argv);
int RunMonteCarloCommand(int argc, char** argv);
int RunLocate(int argc, char** argv);
int RunReport(int argc, char** argv);

// The HTML report and/or the PLY coloured by deviation (either path may be empty).
void WriteCalibrationReport(const ResultRecord& result, const ScanSet& scans,
                            const ParamVector* truth, const std::string& result_path,
                            const std::string& scans_path, const std::string& html_path,
                            const std::string& ply_path, const std::string& plan_path = "");
int RunInitConfig(int argc, char** argv);
int RunCompare(int argc, char** argv);
int RunImport(int argc, char** argv);
int RunPlan(int argc, char** argv);
int RunVerify(int argc, char** argv);

// The parameter table: name, unit, initial, final, std (the result's estimate), [truth,
// final - truth], free or fixed.
void PrintParameterTable(std::FILE* out, const CalibrationResult& result, const ParamVector* truth);

// The hand-eye and plate as the robot's tool and user frame in the scans' convention
// (io/robot_frames.h): numbers, std, and the lines to type into the controller.
void PrintRobotFrames(std::FILE* out, const RobotFrames& frames);

// Per-iteration progress line on stderr.
void PrintProgress(const IterationRecord& r);

// The items of a comma-separated flag value, in order ("" -> none).
std::vector<std::string> CommaItems(const std::string& list);

// "1,2.5,-3" -> {1, 2.5, -3} (throws UsageError naming `flag`).
std::vector<double> ParseNumberList(const std::string& text, const std::string& flag);

// A flag's value as a choice (solver/types.h, io/pose_convention.h): any enum E with
// FromString(text, E*) and Choices(E). Throws UsageError naming the flag and the choices.
template <typename E>
E ParseChoice(const std::string& flag, const std::string& text, E any) {
  E out = any;
  if (!FromString(text, &out)) {
    throw UsageError(flag + " must be " + Choices(any) + " (is \"" + text + "\")");
  }
  return out;
}

// "16x8" -> dN 16, dM 8 (throws UsageError).
ReductionOptions ParseReduction(const std::string& text);

// Scans and options that cannot calibrate (solver/data_checks.h), as an InputError naming the
// scans file or, for a parameter, the configuration file.
void CheckCalibrationInputs(const ScanSet& scans, const CalibrationOptions& options,
                            const std::string& scans_path, const std::string& config_path);

// Refuses to overwrite an input (throws UsageError).
void RefuseOverwrite(const std::string& out, const std::string& input);

// The preamble of the commands that calibrate or apply a calibration, written once.
struct InputFlags {
  bool require_free = true;    // the configuration must free a parameter (calibrate)
  bool check_data = true;      // the data checks of solver/data_checks.h
  std::string default_config;  // used when --config is absent (empty: --config required)
  bool hash_scans = false;     // the scans' SHA-256 beside the parse (ProvenanceOf's users)
};
struct CommandInputs {
  std::string scans_path, config_path;
  CalibrationOptions options;
  ScanSet scans;
  std::optional<ParamVector> truth;
  // The scans file's SHA-256, taken while it was parsed when InputFlags::hash_scans asks (a
  // regular file: on a second thread, 0.2 s of CPU for a full-density calibration's 47 MB);
  // empty: ProvenanceOf takes it.
  std::string scans_sha256;
  const ParamVector* Truth() const { return truth ? &*truth : nullptr; }
};
// Reads --scans, --config (or a result) and --truth; applies the overrides --threads,
// --reduction and --solver where given; options.Check() failing is a UsageError; refuses
// each of `outputs` that names an input; prints the scans' size on stderr.
CommandInputs ReadCommandInputs(const Args& args, const std::vector<std::string>& outputs,
                                const InputFlags& flags = {});
// The inputs by name and SHA-256, and the command line.
Provenance ProvenanceOf(const CommandInputs& in, const char* command, int argc, char** argv);
// Ctrl-C during a solve: the message (nothing written, `out_path` unchanged) and exit 130.
int ReportInterrupted(const char* command, const std::string& out_path);

std::string CommandLine(const char* command, int argc, char** argv);

// Exit code of a run stopped by Ctrl-C (SIGINT) or SIGTERM: 128 + SIGINT, as a shell reports.
constexpr int kExitInterrupted = 130;

// While alive, SIGINT and SIGTERM set flag() instead of killing the process (a second signal
// kills it as usual); the previous handlers come back on destruction.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  const std::atomic<bool>* flag() const;
};
const char* LpcalVersionString();

}  // namespace lpcal

#endif  // LPCAL_TOOLS_COMMANDS_H_
