// Writer of `lpcal-result/1` (docs/formats.md): status, DEV, every parameter, and the
// project's own fields (points, stages, per-iteration history, configuration, provenance,
// timing). Timing is kept in its own top-level "timing" object so that the rest of the file
// is identical between runs on the same inputs.
#ifndef LPCAL_IO_RESULT_IO_H_
#define LPCAL_IO_RESULT_IO_H_

#include <nlohmann/json.hpp>
#include <string>

#include "solver/calibrate.h"

namespace lpcal {

// Where a result came from: the inputs by name and SHA-256 of their contents (as read), the
// command line. The seed and every setting are in the result's full configuration.
struct Provenance {
  std::string scans_path;
  std::string config_path;
  std::string command;
  std::string scans_sha256;
  std::string config_sha256;
};

nlohmann::ordered_json ResultToJson(const CalibrationResult& result,
                                    const CalibrationOptions& options,
                                    const Provenance& provenance);

// A result holding only parameter values (e.g. the truth of a simulation).
nlohmann::ordered_json ParametersResultJson(const ParamVector& values, const ParamFlags& optimized,
                                            double dev_mm);

// Atomically, pretty-printed, newline-terminated.
void WriteJsonFile(const nlohmann::ordered_json& j, const std::string& path);

// v as a JSON number, or null when it is NaN or infinite (JSON has no such numbers).
nlohmann::ordered_json NumberOrNull(double v);

const char* LpcalVersion();
const char* LpcalGitRevision();

}  // namespace lpcal

#endif  // LPCAL_IO_RESULT_IO_H_
