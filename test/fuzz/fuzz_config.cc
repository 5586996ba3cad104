// libFuzzer target for the lpcal-config/1 reader and the parameter part of lpcal-result/1
// (io/config_io.h), both as `--config` and as `--truth` / `--calibration` read them.
//
// Property: any byte string either gives options that pass Check() or throws InputError;
// nothing else. Options that parse are written back (ConfigToJson) and read again, and must
// give the same values.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/config_io.h"
#include "io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::ordered_json j;
  try {
    j = lpcal::ParseJsonText(text, "fuzz.json");
  } catch (const lpcal::InputError&) {
    return 0;
  }
  bool values_read = true;
  try {
    lpcal::ParseParameterValues(j, "fuzz.json");
  } catch (const lpcal::InputError&) {
    values_read = false;  // a clear message
  }
  lpcal::CalibrationOptions options;
  try {
    options = lpcal::ParseConfig(j, "fuzz.json");
  } catch (const lpcal::InputError&) {
    return 0;
  }
  // A configuration is a superset of its parameter values: reading it cannot succeed where
  // reading only its values failed.
  if (!values_read) std::abort();
  if (!options.Check().empty()) std::abort();  // the reader let invalid options through
  const lpcal::CalibrationOptions again =
      lpcal::ParseConfig(lpcal::ConfigToJson(options), "rewritten.json");
  if (again.values != options.values || again.optimize != options.optimize) std::abort();
  return 0;
}
