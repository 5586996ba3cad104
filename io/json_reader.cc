#include "io/json_reader.h"

#include <cmath>
#include <optional>

#include "model/parameters.h"

namespace lpcal {

const JsonReader::ojson& JsonReader::ExpectObject(const ojson& j, const std::string& place) const {
  if (!j.is_object()) Fail(place, "must be an object, is " + TypeName(j));
  return j;
}

const JsonReader::ojson& JsonReader::ExpectArray(const ojson& j, const std::string& place) const {
  if (!j.is_array()) Fail(place, "must be an array, is " + TypeName(j));
  return j;
}

void JsonReader::KnownKeys(const ojson& j, const std::string& place,
                           const std::set<std::string>& known) const {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!known.count(it.key())) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(place.empty() ? it.key() : place + "." + it.key(),
           "unknown key (known here: " + list + ")");
    }
  }
}

double JsonReader::Number(const ojson& j, const std::string& place) const {
  if (!j.is_number()) Fail(place, "must be a number, is " + TypeName(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) Fail(place, "must be finite");
  return v;
}

ParamVector JsonReader::ParamNumbers(const ojson& j, const std::string& place) const {
  ParamVector out;
  out.fill(std::nan(""));
  ExpectObject(j, place);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::optional<int> i = FindParam(it.key());
    if (!i) Fail(place + "." + it.key(), "is not a parameter");
    out[*i] = NumberOrNull(*it, place + "." + it.key());
  }
  return out;
}

const JsonReader::ojson& JsonReader::Required(const ojson& j, const char* key,
                                              const std::string& place) const {
  const ojson* v = Find(j, key);
  if (!v) Fail(Join(place, key), "is missing");
  return *v;
}

void JsonReader::ExpectFormat(const ojson& j, const char* format) const {
  const std::string is = String(Required(j, "format", ""), "format");
  if (is != format) Fail("format", std::string("must be \"") + format + "\" (is \"" + is + "\")");
}

double JsonReader::NumberOrNull(const ojson& j, const std::string& place) const {
  if (j.is_null()) return std::nan("");
  if (!j.is_number()) Fail(place, "must be a number or null, is " + TypeName(j));
  return j.get<double>();
}

int JsonReader::Integer(const ojson& j, const std::string& place) const {
  if (!j.is_number_integer()) Fail(place, "must be a whole number, is " + TypeName(j));
  const long long v = j.get<long long>();
  if (v < -1000000000LL || v > 1000000000LL) Fail(place, "is out of range");
  return static_cast<int>(v);
}

bool JsonReader::Bool(const ojson& j, const std::string& place) const {
  if (!j.is_boolean()) Fail(place, "must be true or false, is " + TypeName(j));
  return j.get<bool>();
}

std::string JsonReader::String(const ojson& j, const std::string& place) const {
  if (!j.is_string()) Fail(place, "must be a string, is " + TypeName(j));
  return j.get<std::string>();
}

int JsonReader::Param(const ojson& j, const std::string& place) const {
  const std::string name = String(j, place);
  const std::optional<int> i = FindParam(name);
  if (!i) Fail(place, "\"" + name + "\" is not a parameter");
  return *i;
}

}  // namespace lpcal
