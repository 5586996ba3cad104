// lpcal's subcommands. Each parses its own flags, calls the library and prints; it returns
// the exit code (0 ok, 1 calibration did not converge, 2 bad input or usage) and lets
// InputError / UsageError propagate to main, which prints them.
#ifndef LPCAL_TOOLS_COMMANDS_H_
#define LPCAL_TOOLS_COMMANDS_H_

#include <cstdio>
#include <string>

#include "model/parameters.h"
#include "solver/calibrate.h"

namespace lpcal {

int RunSimulate(int argc, char** argv);
int RunCalibrate(int argc, char** argv);
int RunReconstruct(int argc, char** argv);
int RunBench(int argc, char** argv);
int RunInitConfig(int argc, char** argv);
int RunCompare(int argc, char** argv);

// The parameter table: name, unit, initial, final, [truth, final - truth], free or fixed.
void PrintParameterTable(std::FILE* out, const CalibrationResult& result, const ParamVector* truth);

// Per-iteration progress line on stderr.
void PrintProgress(const IterationRecord& r);

// Refuses to overwrite an input (throws UsageError).
void RefuseOverwrite(const std::string& out, const std::string& input);

std::string CommandLine(const char* command, int argc, char** argv);
const char* LpcalVersionString();

}  // namespace lpcal

#endif  // LPCAL_TOOLS_COMMANDS_H_
