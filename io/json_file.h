// JSON files as lpcal reads and writes them: a whole file parsed with every error named (the
// file, the line and column, a key given twice in one object, nesting beyond kMaxJsonDepth),
// and written atomically, pretty-printed. The formats themselves are typed in their own
// readers and writers (io/config_io.h, io/result_io.h, io/benchmark_io.h, ...).
#ifndef LPCAL_IO_JSON_FILE_H_
#define LPCAL_IO_JSON_FILE_H_

#include <istream>
#include <nlohmann/json.hpp>
#include <string>

#include "model/parameters.h"

namespace lpcal {

// Reads a whole JSON file (throws InputError naming the file and the parse error, or a key
// that appears twice in one object).
nlohmann::ordered_json ReadJsonFile(const std::string& path);
// The same on text; `name` is used in messages only.
nlohmann::ordered_json ParseJsonText(const std::string& text, const std::string& name);
nlohmann::ordered_json ParseJsonText(std::istream& in, const std::string& name);

// Atomically, pretty-printed, newline-terminated.
void WriteJsonFile(const nlohmann::ordered_json& j, const std::string& path);

// v as a JSON number, or null when it is NaN or infinite (JSON has no such numbers).
nlohmann::ordered_json NumberOrNull(double v);
// {"f": value or null, ...} over the parameters with `include` (JsonReader::ParamNumbers
// reads it back).
nlohmann::ordered_json ParamNumbersJson(const ParamVector& values, const ParamFlags& include);

}  // namespace lpcal

#endif  // LPCAL_IO_JSON_FILE_H_
