#include "io/json_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "io/atomic_file.h"
#include "io/input_error.h"

namespace lpcal {

using ojson = nlohmann::ordered_json;

ojson NumberOrNull(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

ojson ParamNumbersJson(const ParamVector& values, const ParamFlags& include) {
  ojson j = ojson::object();
  for (int i = 0; i < kNumParams; ++i) {
    if (include[i]) j[ParamName(i)] = NumberOrNull(values[i]);
  }
  return j;
}

ojson ParseJsonText(std::istream& in, const std::string& name) {
  // The parser callback sees every object's keys: a key given twice would otherwise be
  // resolved silently (nlohmann keeps one), so it is an error naming the object. Each frame
  // keeps only its own key or index; a place is spelled out only for a message.
  struct Frame {
    bool object;
    std::string key;   // the key being read (objects)
    size_t index = 0;  // the element count (arrays)
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  auto place_of = [&stack](size_t depth) {  // the path of the value frame `depth` holds
    std::string p;
    for (size_t i = 0; i < depth; ++i) {
      const Frame& f = stack[i];
      if (f.object) {
        p += (p.empty() ? "" : ".") + f.key;
      } else {
        p += "[" + std::to_string(f.index) + "]";
      }
    }
    return p;
  };
  auto count_value = [&stack]() {
    if (!stack.empty() && !stack.back().object) ++stack.back().index;
  };
  const ojson::parser_callback_t callback = [&](int /*depth*/, ojson::parse_event_t event,
                                                ojson& parsed) {
    switch (event) {
      case ojson::parse_event_t::object_start:
      case ojson::parse_event_t::array_start:
        if (stack.size() >= kMaxJsonDepth) {
          throw InputError(name, place_of(stack.size()),
                           "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                               " levels: this is not an lpcal file");
        }
        stack.push_back(Frame{event == ojson::parse_event_t::object_start, "", 0, {}});
        break;
      case ojson::parse_event_t::key: {
        const std::string k = parsed.get<std::string>();
        Frame& top = stack.back();
        if (!top.keys.insert(k).second) {
          throw InputError(name, place_of(stack.size() - 1), "key \"" + k + "\" appears twice");
        }
        top.key = k;
        break;
      }
      case ojson::parse_event_t::object_end:
      case ojson::parse_event_t::array_end:
        stack.pop_back();
        count_value();
        break;
      case ojson::parse_event_t::value:
        count_value();
        break;
    }
    return true;
  };
  try {
    return ojson::parse(in, callback);
  } catch (const ojson::exception& e) {
    // parse_error (syntax) and out_of_range (a number beyond a double, e.g. 1e999).
    throw InputError(name, "", "not valid JSON: " + JsonErrorText(e));
  }
}

ojson ParseJsonText(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  return ParseJsonText(in, name);
}

ojson ReadJsonFile(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "", std::string("cannot be opened (") + std::strerror(errno) + ")");
  return ParseJsonText(in, path);
}

void WriteJsonFile(const ojson& j, const std::string& path) {
  const std::string text = j.dump(2) + "\n";
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace lpcal
