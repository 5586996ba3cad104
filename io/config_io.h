// Reader and writer of `lpcal-config/1`, and of the parameter part of `lpcal-result/1`
// wherever a configuration is read (docs/formats.md).
#ifndef LPCAL_IO_CONFIG_IO_H_
#define LPCAL_IO_CONFIG_IO_H_

#include <nlohmann/json.hpp>
#include <string>

#include "io/json_file.h"
#include "solver/calibration_options.h"
#include "solver/locate.h"

namespace lpcal {

constexpr const char* kConfigFormat = "lpcal-config/1";
constexpr const char* kResultFormat = "lpcal-result/1";

// A configuration, or a result file (its parameters read as initial values, its recorded
// configuration, if any, as the settings). Throws InputError; the options pass Check().
CalibrationOptions ReadConfig(const std::string& path);
// `require_free`: see CalibrationOptions::Check.
CalibrationOptions ParseConfig(const nlohmann::ordered_json& j, const std::string& name,
                               bool require_free = true);

// Only the parameter values of a configuration or result file (for --truth, --calibration);
// none needs to be marked optimize.
ParamVector ReadParameterValues(const std::string& path);
ParamVector ParseParameterValues(const nlohmann::ordered_json& j, const std::string& name);

// The parameters of a result, configuration or truth file and its DEV (NaN when the file
// holds none): what lpcal compare reads.
struct CalibrationValues {
  ParamVector values{};
  double dev_mm = 0.0;
};
CalibrationValues ReadCalibrationValues(const std::string& path);

// The covariance of a calibration result (its "uncertainty" section: the matrix that `std`
// is the root of), restricted to the intrinsics and the hand-eye pose (`with_plate`: the
// plate's pose too); empty when the file holds none (a configuration, an older result).
// Throws InputError on a malformed one.
ParameterCovariance ReadCalibrationCovariance(const std::string& path, bool with_plate = false);

// The full configuration, defaults included.
nlohmann::ordered_json ConfigToJson(const CalibrationOptions& options);

}  // namespace lpcal

#endif  // LPCAL_IO_CONFIG_IO_H_
