#include "io/scans_simdjson.h"

#include <simdjson.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string_view>

#include "io/input_error.h"

namespace lpcal {

static_assert(kScansTextPadding >= simdjson::SIMDJSON_PADDING, "simdjson reads past the text");

namespace {

namespace od = simdjson::ondemand;
using od::json_type;

// Thrown where the text leaves what this reader reads exactly as the SAX reader does (the
// header's list); simdjson's own errors arrive as simdjson::simdjson_error.
struct Refused {};

// Containers open around a value beyond which the text is refused: one fewer than the SAX
// reader's limit (scans_io.cc refuses a container opened with kMaxJsonDepth already open).
constexpr size_t kDeepest = kMaxJsonDepth - 1;

// A string's text between its quotes (raw: simdjson has found its closing quote), refused
// with an escape or a control character (the header).
std::string_view Plain(const char* raw) {
  const char* p = raw;
  for (; *p != '"'; ++p) {
    if (*p == '\\' || static_cast<unsigned char>(*p) < 0x20) throw Refused{};
  }
  return std::string_view(raw, static_cast<size_t>(p - raw));
}

std::string_view Key(od::field& f) { return Plain(f.key().raw()); }

std::string_view String(od::value v) {
  if (v.type() != json_type::string) throw Refused{};
  return Plain(v.get_raw_json_string().value().raw());
}

// simdjson 3.0 (Debian 12's) reads some numbers of more than 19 digits wrong: with a zero
// integer part the digits overflow its 64-bit accumulator unnoticed ("0.95000000000000000000"
// reads 0.0276628: simdjson issue #2093, fixed in 3.6.3; measured here on
// "0.1000000000000000055511151231257827", read as 4.1e-16). Such a number is left to the SAX
// reader: a token (with the spaces after it) of at most 19 characters has at most 19 digits;
// a longer one is counted.
bool FewDigits(std::string_view token) {
  if (token.size() <= 19) return true;
  int digits = 0;
  for (char ch : token) {
    if (ch == 'e' || ch == 'E') break;
    if (ch >= '0' && ch <= '9') ++digits;
  }
  return digits <= 19;
}

// v read as a number into *d: true; false if it is no number. Refused (the header): a number
// the SAX reader would refuse or read otherwise.
bool ReadNumber(od::value& v, double* d) {
  const std::string_view token = v.raw_json_token();
  if (v.get_double().get(*d) != simdjson::SUCCESS) return false;
  if (!std::isfinite(*d) || (*d == 0.0 && std::signbit(*d)) || !FewDigits(token)) throw Refused{};
  return true;
}

// A finite number, as the SAX reader's double; "-0" (and "-0.0") refused (the header).
double Number(od::value v) {
  double d = 0.0;
  if (!ReadNumber(v, &d)) throw Refused{};
  return d;
}

// A value under a key the format does not know: every part checked (On-Demand does not
// validate what it skips), nothing kept. open: the containers open around it.
void Walk(od::value v, size_t open) {
  switch (v.type()) {
    case json_type::object: {
      if (open >= kDeepest) throw Refused{};
      for (od::field f : v.get_object()) {
        Key(f);
        Walk(f.value(), open + 1);
      }
      break;
    }
    case json_type::array:
      if (open >= kDeepest) throw Refused{};
      for (od::value e : v.get_array()) Walk(e, open + 1);
      break;
    case json_type::string:
      String(v);
      break;
    case json_type::number:
      Number(v);
      break;
    case json_type::boolean:
      v.get_bool().value();
      break;
    case json_type::null:
      if (!v.is_null().value()) throw Refused{};
      break;
  }
}

// Every key of one object once (the SAX reader refuses a key given twice).
class Keys {
 public:
  std::string_view Next(od::field& f) {
    const std::string_view k = Key(f);
    if (!seen_.insert(k).second) throw Refused{};
    return k;
  }

 private:
  std::set<std::string_view> seen_;  // views into the text
};

void ReadPoses(od::value v, ScanBuild* b) {
  if (v.type() != json_type::array) throw Refused{};
  b->has_poses = true;
  for (od::value row : v.get_array()) {
    if (row.type() != json_type::array) throw Refused{};
    b->poses.emplace_back();
    size_t n = 0;
    for (od::value e : row.get_array()) {
      const double d = Number(e);
      if (n < kMaxPoseNumbers) b->poses.back()[n] = d;
      ++n;
    }
    b->pose_lengths.push_back(n);
  }
}

// A profile row: numbers v or null (image_v), or pairs [x, z] (sensor_xz); both kept as the
// SAX reader keeps them, for the check to refuse a mixture (scans_io.cc).
void ReadProfiles(od::value v, ScanBuild* b) {
  if (v.type() != json_type::array) throw Refused{};
  b->has_profiles = true;
  for (od::value row : v.get_array()) {
    if (row.type() != json_type::array) throw Refused{};
    uint32_t length = 0;
    for (od::value e : row.get_array()) {
      double d = 0.0;
      if (ReadNumber(e, &d)) {
        b->values.push_back(d);
        b->has_values = true;
      } else if (e.type() == json_type::null) {
        if (!e.is_null().value()) throw Refused{};
        b->values.push_back(std::nan(""));
        b->has_values = true;
      } else if (e.type() == json_type::array) {
        b->has_pairs = true;
        int n = 0;
        for (od::value x : e.get_array()) {
          const double d = Number(x);
          if (n == 0) b->xs.push_back(d);
          if (n == 1) b->zs.push_back(d);
          if (++n > 2) throw Refused{};
        }
        if (n != 2) throw Refused{};
      } else {
        throw Refused{};
      }
      ++length;
    }
    b->row_lengths.push_back(length);
  }
}

void ReadScan(od::value v, ScanBuild* b) {
  if (v.type() != json_type::object) throw Refused{};
  Keys keys;
  for (od::field f : v.get_object()) {
    const std::string_view k = keys.Next(f);
    od::value value = f.value();
    if (k == "id") {
      if (value.type() == json_type::string) {
        b->id = std::string(String(value));
      } else if (value.type() == json_type::number) {
        std::ostringstream os;  // as the SAX reader names a numeric id
        os << Number(value);
        b->id = os.str();
      } else {
        throw Refused{};
      }
      b->has_id = true;
    } else if (k == "poses") {
      ReadPoses(value, b);
    } else if (k == "profiles") {
      ReadProfiles(value, b);
    } else {
      Walk(value, 3);  // root, scans, the scan
    }
  }
}

void ReadImage(od::value v, ScansContent* c) {
  if (v.type() != json_type::object) throw Refused{};
  c->has_image = true;
  Keys keys;
  for (od::field f : v.get_object()) {
    const std::string_view k = keys.Next(f);
    if (k == "width" || k == "height") {
      const double d = Number(f.value());
      if (d != std::floor(d) || d < 1 || d > 65535) throw Refused{};
      (k == "width" ? c->width : c->height) = static_cast<long long>(d);
      if (k == "width") c->has_width = true;
    } else {
      Walk(f.value(), 2);  // root, image
    }
  }
}

void ReadRoot(od::document& doc, ScansContent* c) {
  if (doc.type() != json_type::object) throw Refused{};
  Keys keys;
  for (od::field f : doc.get_object()) {
    const std::string_view k = keys.Next(f);
    od::value value = f.value();
    if (k == "format") {
      c->format = std::string(String(value));
      c->has_format = true;
    } else if (k == "pose_convention") {
      c->pose_convention = std::string(String(value));
    } else if (k == "points") {
      c->points = std::string(String(value));
    } else if (k == "image") {
      ReadImage(value, c);
    } else if (k == "scans") {
      if (value.type() != json_type::array) throw Refused{};
      c->has_scans = true;
      for (od::value scan : value.get_array()) {
        c->scans.emplace_back();
        ReadScan(scan, &c->scans.back());
      }
    } else {
      Walk(value, 1);  // root
    }
  }
}

}  // namespace

bool ParseScansFast(const char* text, size_t size, ScansContent* out) {
  try {
    od::parser parser;
    od::document doc = parser.iterate(text, size, size + kScansTextPadding);
    ReadRoot(doc, out);
    // Only whitespace after the object: On-Demand stops at its end, so the object is skipped
    // once more from the start to find where it ends (over simdjson's index of the text).
    doc.rewind();
    const std::string_view root = doc.raw_json();
    for (const char* p = root.data() + root.size(); p < text + size; ++p) {
      if (*p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') return false;
    }
    return true;
  } catch (const simdjson::simdjson_error&) {
    return false;
  } catch (const Refused&) {
    return false;
  }
}

}  // namespace lpcal
