// Typed reads of the values of one JSON file at named places ("solver.powell.seed",
// "uncertainty.correlation[2]"): each failure an InputError naming the file, the place and
// what is wrong. The readers of io/ share it (config_io.cc, result_io.cc); it is internal to
// io/ and not installed.
#ifndef LPCAL_IO_JSON_READER_H_
#define LPCAL_IO_JSON_READER_H_

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "io/input_error.h"
#include "model/parameters.h"

namespace lpcal {

class JsonReader {
 public:
  using ojson = nlohmann::ordered_json;

  explicit JsonReader(std::string name) : name_(std::move(name)) {}
  const std::string& name() const { return name_; }

  [[noreturn]] void Fail(const std::string& place, const std::string& what) const {
    throw InputError(name_, place, what);
  }
  static std::string TypeName(const ojson& j) { return j.type_name(); }
  // "place.key", or "key" at the top level.
  static std::string Join(const std::string& place, const char* key) {
    return place.empty() ? std::string(key) : place + "." + key;
  }

  const ojson& ExpectObject(const ojson& j, const std::string& place) const;
  const ojson& ExpectArray(const ojson& j, const std::string& place) const;
  // Every key of j must be in `known`.
  void KnownKeys(const ojson& j, const std::string& place,
                 const std::set<std::string>& known) const;

  double Number(const ojson& j, const std::string& place) const;        // finite
  double NumberOrNull(const ojson& j, const std::string& place) const;  // null: NaN
  int Integer(const ojson& j, const std::string& place) const;          // within +-1e9
  bool Bool(const ojson& j, const std::string& place) const;
  std::string String(const ojson& j, const std::string& place) const;
  int Param(const ojson& j, const std::string& place) const;  // a parameter's name: its index
  // {"f": number or null, ...}: every key a parameter's name; the parameters absent and
  // those null read as NaN.
  ParamVector ParamNumbers(const ojson& j, const std::string& place) const;

  // j[key], failing "is missing" at place.key when absent.
  const ojson& Required(const ojson& j, const char* key, const std::string& place) const;
  // The top-level "format" must be `format`.
  void ExpectFormat(const ojson& j, const char* format) const;

  // A choice (solver/types.h, io/pose_convention.h) by its name: any enum E with
  // FromString(name, E*) and Choices(E).
  template <typename E>
  E Choice(const ojson& j, const std::string& place, E any) const {
    const std::string name = String(j, place);
    E out = any;
    if (!FromString(name, &out)) Fail(place, "must be " + Choices(any) + " (is \"" + name + "\")");
    return out;
  }

  // j[key], or nullptr when absent.
  static const ojson* Find(const ojson& j, const char* key) {
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
  }
  // fn(value, its place) when j holds key.
  template <typename Fn>
  void IfPresent(const ojson& j, const char* key, const std::string& place, Fn fn) const {
    if (const ojson* v = Find(j, key)) fn(*v, Join(place, key));
  }

 private:
  std::string name_;
};

}  // namespace lpcal

#endif  // LPCAL_IO_JSON_READER_H_
