#include "io/scans_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/atomic_file.h"
#include "io/file_text.h"
#include "io/input_error.h"
#include "io/pose_convention.h"
#include "io/scans_content.h"
#include "io/scans_simdjson.h"

namespace lpcal {

namespace {

using json = nlohmann::json;

// The defect of a "format" that is not lpcal-scans/1.
std::string FormatMismatch(const std::string& format) {
  return "is \"" + format + "\", expected \"" + kScansFormat + "\"" +
         (format.rfind("lpcal-", 0) == 0
              ? " (is this a configuration, result or plan file given as scans?)"
              : "");
}

// Where in the document the parser is. Only the shapes of lpcal-scans/1 are tracked;
// anything under an unknown key is skipped (files may carry extra fields).
enum class Ctx {
  kRoot,        // top-level object
  kImage,       // "image": {...}
  kScans,       // "scans": [...]
  kScan,        // scans[i]: {...}
  kPoses,       // scans[i].poses: [...]
  kPoseRow,     // scans[i].poses[r]: [...]
  kProfiles,    // scans[i].profiles: [...]
  kProfileRow,  // scans[i].profiles[r]: [...]
  kPair,        // scans[i].profiles[r][k]: [x, z] (sensor_xz)
  kSkip,        // inside something we ignore
};

struct Frame {
  Ctx ctx;
  std::string key;             // the key being read in an object frame
  size_t index = 0;            // the element count in an array frame
  std::set<std::string> seen;  // keys seen in an object frame
};

// Results in the ScansContent base (io/scans_content.h).
class ScansSax : public nlohmann::json_sax<json>, public ScansContent {
 public:
  explicit ScansSax(std::string name) : name_(std::move(name)) {}

  // First error (set once; parsing stops).
  std::unique_ptr<InputError> error;

  bool null() override { return Scalar(Kind::kNull, 0.0, nullptr); }
  bool boolean(bool) override { return Scalar(Kind::kBool, 0.0, nullptr); }
  bool number_integer(number_integer_t v) override {
    return Scalar(Kind::kNumber, static_cast<double>(v), nullptr);
  }
  bool number_unsigned(number_unsigned_t v) override {
    return Scalar(Kind::kNumber, static_cast<double>(v), nullptr);
  }
  bool number_float(number_float_t v, const string_t&) override {
    return Scalar(Kind::kNumber, v, nullptr);
  }
  bool string(string_t& s) override { return Scalar(Kind::kString, 0.0, &s); }
  bool binary(binary_t&) override { return Scalar(Kind::kBool, 0.0, nullptr); }

  bool start_object(std::size_t) override {
    if (stack_.size() >= kMaxJsonDepth) return TooDeep();
    if (stack_.empty()) {
      stack_.push_back({Ctx::kRoot, "", 0, {}});
      return true;
    }
    Frame& top = stack_.back();
    Ctx next = Ctx::kSkip;
    if (top.ctx == Ctx::kRoot && top.key == "image") {
      has_image = true;
      next = Ctx::kImage;
    } else if (top.ctx == Ctx::kScans) {
      scans.emplace_back();
      next = Ctx::kScan;
    } else if (top.ctx != Ctx::kSkip && !IsIgnoredKey(top)) {
      return Fail(Here(), "expected " + Expected(top) + ", found an object");
    }
    stack_.push_back({next, "", 0, {}});
    return true;
  }

  bool key(string_t& k) override {
    Frame& top = stack_.back();
    if (top.ctx != Ctx::kSkip && !top.seen.insert(k).second) {
      return Fail(Here(), "key \"" + k + "\" appears twice");
    }
    top.key = k;
    return true;
  }

  bool end_object() override {
    stack_.pop_back();
    if (!stack_.empty()) Advance();
    return true;
  }

  bool start_array(std::size_t) override {
    if (stack_.size() >= kMaxJsonDepth) return TooDeep();
    if (stack_.empty()) return Fail("", "the file must hold a JSON object, found an array");
    Frame& top = stack_.back();
    Ctx next = Ctx::kSkip;
    if (top.ctx == Ctx::kRoot && top.key == "scans") {
      has_scans = true;
      next = Ctx::kScans;
    } else if (top.ctx == Ctx::kScan && top.key == "poses") {
      scans.back().has_poses = true;
      next = Ctx::kPoses;
    } else if (top.ctx == Ctx::kScan && top.key == "profiles") {
      scans.back().has_profiles = true;
      next = Ctx::kProfiles;
    } else if (top.ctx == Ctx::kPoses) {
      scans.back().poses.emplace_back();
      scans.back().pose_lengths.push_back(0);
      next = Ctx::kPoseRow;
    } else if (top.ctx == Ctx::kProfiles) {
      scans.back().row_lengths.push_back(0);
      next = Ctx::kProfileRow;
    } else if (top.ctx == Ctx::kProfileRow) {
      ScanBuild& b = scans.back();
      b.has_pairs = true;
      b.pair_length = 0;
      ++b.row_lengths.back();
      next = Ctx::kPair;
    } else if (top.ctx != Ctx::kSkip && !IsIgnoredKey(top)) {
      return Fail(Here(), "expected " + Expected(top) + ", found an array");
    }
    stack_.push_back({next, "", 0, {}});
    return true;
  }

  bool end_array() override {
    if (stack_.back().ctx == Ctx::kPair && scans.back().pair_length != 2) {
      const int n = scans.back().pair_length;
      stack_.pop_back();  // the place is the pair's, in its profile
      return Fail(Here(), "has " + std::to_string(n) + (n == 1 ? " number" : " numbers") +
                              ": a sensor_xz pair must be [x, z] in mm (an image_v profile holds "
                              "numbers v, or null)");
    }
    stack_.pop_back();
    if (!stack_.empty()) Advance();
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    if (!error) {
      std::string what = JsonErrorText(ex);
      if (ex.id == 406) what += " at byte " + std::to_string(position);  // no line given
      if (last_token.empty() || position == 0) what = "empty or truncated file: " + what;
      error = std::make_unique<InputError>(name_, "", "not valid JSON: " + what);
    }
    return false;
  }

 private:
  enum class Kind { kNull, kBool, kNumber, kString };

  bool Scalar(Kind kind, double number, string_t* text) {
    if (stack_.empty()) return Fail("", "the file must hold a JSON object");
    Frame& top = stack_.back();
    switch (top.ctx) {
      case Ctx::kRoot:
        if (top.key == "format") {
          if (kind != Kind::kString) return Fail("format", "must be a string (\"lpcal-scans/1\")");
          format = *text;
          has_format = true;
          // Another format (lpcal writes "format" first): its own message at once, not the
          // first of its fields that a scans file does not hold.
          if (format != kScansFormat) return Fail("format", FormatMismatch(format));
        } else if (top.key == "pose_convention") {
          if (kind != Kind::kString) return Fail("pose_convention", "must be a string");
          pose_convention = *text;
        } else if (top.key == "points") {
          if (kind != Kind::kString) {
            return Fail("points", "must be \"image_v\" or \"sensor_xz\"");
          }
          points = *text;
        } else if (top.key == "image" || top.key == "scans") {
          return Fail(top.key, std::string("must be ") +
                                   (top.key == "image" ? "an object" : "an array of scans"));
        }
        break;
      case Ctx::kImage:
        if (top.key == "width" || top.key == "height") {
          if (kind != Kind::kNumber || number != std::floor(number) || number < 1 ||
              number > 65535) {
            return Fail("image." + top.key, "must be a whole number of pixels from 1 to 65535");
          }
          (top.key == "width" ? width : height) = static_cast<long long>(number);
          if (top.key == "width") has_width = true;
        }
        break;
      case Ctx::kScans:
        return Fail(Here(), "each scan must be an object with \"poses\" and \"profiles\"");
      case Ctx::kScan: {
        ScanBuild& s = scans.back();
        if (top.key == "id") {
          if (kind == Kind::kString) {
            s.id = *text;
          } else if (kind == Kind::kNumber) {
            std::ostringstream os;
            os << number;
            s.id = os.str();
          } else {
            return Fail(Here(), "must be a string");
          }
          s.has_id = true;
        } else if (top.key == "poses" || top.key == "profiles") {
          return Fail(Here(), "must be an array of rows");
        }
        break;
      }
      case Ctx::kPoses:
        return Fail(Here(), "each pose must be an array [x, y, z, rx, ry, rz]");
      case Ctx::kPoseRow: {
        ScanBuild& s = scans.back();
        size_t& n = s.pose_lengths.back();
        if (kind != Kind::kNumber) return Fail(Here(), "a pose value must be a number");
        if (!std::isfinite(number)) return Fail(Here(), "is not a finite number");
        if (n < kMaxPoseNumbers) s.poses.back()[n] = number;
        ++n;
        break;
      }
      case Ctx::kProfiles:
        return Fail(Here(),
                    "each profile must be an array of v values (null where nothing "
                    "was detected)");
      case Ctx::kProfileRow: {
        ScanBuild& s = scans.back();
        if (kind == Kind::kNull) {
          s.values.push_back(std::nan(""));
        } else if (kind == Kind::kNumber) {
          if (!std::isfinite(number)) return Fail(Here(), "is not a finite number");
          s.values.push_back(number);
        } else {
          return Fail(Here(), "must be a number (the row v) or null, or a pair [x, z]");
        }
        s.has_values = true;
        ++s.row_lengths.back();
        break;
      }
      case Ctx::kPair: {
        ScanBuild& s = scans.back();
        if (kind != Kind::kNumber) return Fail(Here(), "must be a number (mm)");
        if (!std::isfinite(number)) return Fail(Here(), "is not a finite number");
        if (s.pair_length == 0) s.xs.push_back(number);
        if (s.pair_length == 1) s.zs.push_back(number);
        ++s.pair_length;
        break;
      }
      case Ctx::kSkip:
        break;
    }
    Advance();
    return true;
  }

  // After a value, count it (only array frames read the count, as the element index).
  void Advance() { ++stack_.back().index; }

  bool IsIgnoredKey(const Frame& f) const {
    if (f.ctx == Ctx::kRoot)
      return f.key != "format" && f.key != "image" && f.key != "scans" &&
             f.key != "pose_convention" && f.key != "points";
    if (f.ctx == Ctx::kImage) return f.key != "width" && f.key != "height";
    if (f.ctx == Ctx::kScan) return f.key != "id" && f.key != "poses" && f.key != "profiles";
    return false;
  }

  std::string Expected(const Frame& f) const {
    switch (f.ctx) {
      case Ctx::kRoot:
        return f.key == "image" ? "an object" : f.key == "scans" ? "an array" : "a string";
      case Ctx::kImage:
        return "a whole number";
      case Ctx::kScans:
        return "a scan object";
      case Ctx::kScan:
        return f.key == "id" ? "a string" : "an array";
      case Ctx::kPoses:
        return "a pose array";
      case Ctx::kPoseRow:
        return "a number";
      case Ctx::kProfiles:
        return "a profile array";
      case Ctx::kProfileRow:
        return "a number, null or a pair [x, z]";
      case Ctx::kPair:
        return "a number";
      default:
        return "a value";
    }
  }

  // The place of the value being read, e.g. scans[3] (id "a"): profiles[17][200].
  std::string Here() const {
    std::string s;
    for (size_t i = 0; i < stack_.size(); ++i) {
      const Frame& f = stack_[i];
      switch (f.ctx) {
        case Ctx::kRoot:
        case Ctx::kImage:
          if (!f.key.empty()) s += (s.empty() ? "" : ".") + f.key;
          break;
        case Ctx::kScans: {
          s += "[" + std::to_string(f.index) + "]";
          if (i + 1 < stack_.size() && scans.back().has_id)
            s += " (id \"" + scans.back().id + "\")";
          break;
        }
        case Ctx::kScan:
          s += ": " + f.key;
          break;
        case Ctx::kPoses:
        case Ctx::kProfiles:
        case Ctx::kPoseRow:
        case Ctx::kProfileRow:
        case Ctx::kPair:
          s += "[" + std::to_string(f.index) + "]";
          break;
        case Ctx::kSkip:
          break;
      }
    }
    return s;
  }

  bool Fail(const std::string& place, const std::string& what) {
    if (!error) error = std::make_unique<InputError>(name_, place, what);
    return false;
  }

  bool TooDeep() {
    return Fail(Here(), "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                            " levels: this is not an lpcal-scans/1 file");
  }

  std::string name_;
  std::vector<Frame> stack_;
};

std::string ScanPlace(size_t index, const ScanBuild& s) {
  std::string p = "scans[" + std::to_string(index) + "]";
  if (s.has_id) p += " (id \"" + s.id + "\")";
  return p;
}

// Unit mistakes seen over the whole file: a robot flange that never leaves a 5 mm cube round
// the base origin is in metres, and orientations that never exceed 2*pi are in radians.
// (One pose alone would be ambiguous; every pose of the file together is not: scanning the
// plate takes the flange hundreds of millimetres from the base and, in this convention, tilts
// of tens of degrees.)
// max_position, max_angle: the largest |x|, |y|, |z| and |rx|, |ry|, |rz| of the file.
// What is wrong with the units of a whole file's poses (empty: nothing), from the largest
// position and (for angles in degrees) the largest angle over every pose.
std::string PoseUnitsDefect(double max_position, double max_angle) {
  constexpr double kTwoPi = 6.283185307179586;
  std::ostringstream w;
  if (max_position < 5.0) {
    w << "every robot position lies within +-5 mm of the base origin (largest |x|, |y|, |z| = "
      << max_position << "): are they in metres? positions must be in millimetres (x 1000)";
  } else if (max_angle > 0.2 && max_angle <= kTwoPi + 1e-9) {
    w << "every robot angle lies within +-2 pi (largest |rx|, |ry|, |rz| = " << max_angle
      << "): are they in radians? angles must be in degrees (x 57.29578)";
  }
  return w.str();
}

void CheckPoseUnits(double max_position, double max_angle, const std::string& name) {
  const std::string defect = PoseUnitsDefect(max_position, max_angle);
  if (!defect.empty()) throw InputError(name, "scans[*].poses", defect);
}

// The checks of what either reader took from the file (io/scans_content.h), and the ScanSet.
ScanSet Finish(ScansContent& sax, const std::string& name) {
  if (!sax.has_format) throw InputError(name, "format", "missing (expected \"lpcal-scans/1\")");
  if (sax.format != kScansFormat) throw InputError(name, "format", FormatMismatch(sax.format));
  PoseConvention convention = PoseConvention::kXyzFixedDeg;
  if (!FromString(sax.pose_convention, &convention)) {
    throw InputError(name, "pose_convention",
                     "unknown convention \"" + sax.pose_convention +
                         "\" (known: " + Choices(convention) +
                         "; xyz_fixed_deg is R = Rz(rz) Ry(ry) Rx(rx), degrees)");
  }
  PointForm points = PointForm::kImageV;
  if (!FromString(sax.points, &points)) {
    throw InputError(name, "points",
                     "is \"" + sax.points + "\": must be " + Choices(points) +
                         " (sub-pixel image rows, or a factory-calibrated sensor's [x, z] pairs)");
  }
  const bool xz = points == PointForm::kSensorXz;
  if (!xz && !sax.has_image)
    throw InputError(name, "image", "missing (expected {\"width\": ..., \"height\": ...})");
  if (!xz && !sax.has_width) throw InputError(name, "image.width", "missing");
  if (!sax.has_scans) throw InputError(name, "scans", "missing");
  if (sax.scans.empty()) throw InputError(name, "scans", "is empty: there is nothing to calibrate");
  ScanSet out;
  out.points = points;
  out.width = xz ? 0 : static_cast<int>(sax.width);
  out.pose_convention = ToString(convention);
  // A sensor_xz file needs no image (docs/formats.md): one given is ignored whole, as the
  // writer leaves it out (a height kept here was lost on the way back; found by fuzz_scans).
  out.height = xz ? 0 : static_cast<int>(sax.height);
  std::set<std::string> ids;
  double max_position = 0.0, max_angle = 0.0;  // for CheckPoseUnits
  double max_xz = 0.0;                         // sensor_xz: for the metres check
  for (size_t k = 0; k < sax.scans.size(); ++k) {
    ScanBuild& b = sax.scans[k];
    const std::string place = ScanPlace(k, b);
    if (!b.has_poses) throw InputError(name, place, "\"poses\" is missing");
    if (!b.has_profiles) throw InputError(name, place, "\"profiles\" is missing");
    if (b.poses.size() != b.row_lengths.size()) {
      throw InputError(name, place,
                       std::to_string(b.poses.size()) + " poses but " +
                           std::to_string(b.row_lengths.size()) +
                           " profiles: there must be one pose per profile");
    }
    if (b.poses.empty()) throw InputError(name, place, "is empty (no profile)");
    for (size_t r = 0; r < b.pose_lengths.size(); ++r) {
      if (static_cast<int>(b.pose_lengths[r]) != PoseNumbers(convention)) {
        throw InputError(name, place + ": poses[" + std::to_string(r) + "]",
                         "has " + std::to_string(b.pose_lengths[r]) + " values, expected " +
                             std::to_string(PoseNumbers(convention)) + " (" +
                             PoseNumbersDescription(convention) + ")");
      }
      const RawPose& p = b.poses[r];
      const PoseDefect defect = CheckConventionPose(convention, p.data());
      if (!defect.what.empty()) {
        throw InputError(name,
                         place + ": poses[" + std::to_string(r) + "]" +
                             (defect.index >= 0 ? "[" + std::to_string(defect.index) + "]" : ""),
                         defect.what + " (pose_convention " + ToString(convention) + ")");
      }
      for (int axis = 0; axis < 3; ++axis) {
        max_position = std::max(max_position, std::abs(p[PositionIndex(convention, axis)]));
      }
      if (AnglesInDegrees(convention)) {
        for (int j = 3; j < 6; ++j) max_angle = std::max(max_angle, std::abs(p[j]));
      }
    }
    size_t offset = 0;
    size_t detected = 0;
    if (xz && b.has_values) {
      throw InputError(name, place + ": profiles",
                       "hold numbers, but the file's \"points\" is \"sensor_xz\": each profile "
                       "must be a list of [x, z] pairs");
    }
    if (!xz && b.has_pairs) {
      throw InputError(name, place + ": profiles",
                       "hold [x, z] pairs: set \"points\": \"sensor_xz\" at the top level for a "
                       "factory-calibrated sensor's output (image_v profiles are rows v per "
                       "column)");
    }
    if (xz) {
      for (size_t k = 0; k < b.xs.size(); ++k) {
        max_xz = std::max({max_xz, std::abs(b.xs[k]), std::abs(b.zs[k])});
        if (std::abs(b.xs[k]) > 1e4 || std::abs(b.zs[k]) > 1e4) {
          size_t r = 0, at = k;  // the profile and pair of point k, for the message
          while (r < b.row_lengths.size() && at >= b.row_lengths[r]) at -= b.row_lengths[r++];
          throw InputError(
              name, place + ": profiles[" + std::to_string(r) + "][" + std::to_string(at) + "]",
              "lies beyond 10 m of the sensor: x and z must be in millimetres");
        }
      }
      detected = b.xs.size();
    }
    for (size_t r = 0; r < b.row_lengths.size() && !xz; ++r) {
      if (static_cast<long long>(b.row_lengths[r]) != sax.width) {
        throw InputError(name, place + ": profiles[" + std::to_string(r) + "]",
                         "has " + std::to_string(b.row_lengths[r]) + " values, expected " +
                             std::to_string(sax.width) + " (image.width)");
      }
      for (long long u = 0; u < sax.width; ++u) {
        const double v = b.values[offset + u];
        if (std::isnan(v)) continue;
        ++detected;
        const double top = sax.height > 0 ? sax.height - 0.5 : 65535.0;
        if (v < -0.5 || v > top) {
          std::ostringstream w;
          w << "v = " << v << " lies outside the image rows [-0.5, " << top << "]";
          throw InputError(
              name, place + ": profiles[" + std::to_string(r) + "][" + std::to_string(u) + "]",
              w.str());
        }
      }
      offset += b.row_lengths[r];
    }
    if (detected == 0) throw InputError(name, place, "has no detected point (every value is null)");
    Scan scan;
    scan.id = b.has_id ? b.id : std::to_string(k);
    if (!ids.insert(scan.id).second) {
      throw InputError(name, place, "id \"" + scan.id + "\" is used by an earlier scan too");
    }
    scan.base_from_flange.reserve(b.poses.size());
    scan.pose_numbers.reserve(b.poses.size() * PoseNumbers(convention));
    for (const RawPose& p : b.poses) {
      scan.base_from_flange.push_back(RigidFromConvention(convention, p.data()));
      scan.pose_numbers.insert(scan.pose_numbers.end(), p.begin(),
                               p.begin() + PoseNumbers(convention));
    }
    if (xz) {
      scan.x = std::move(b.xs);
      scan.v = std::move(b.zs);
      scan.point_begin.assign(1, 0);
      for (uint32_t n : b.row_lengths) scan.point_begin.push_back(scan.point_begin.back() + n);
    } else {
      scan.v = std::move(b.values);
    }
    b = ScanBuild();
    out.scans.push_back(std::move(scan));
  }
  CheckPoseUnits(max_position, max_angle, name);
  if (xz && max_xz < 1.0) {
    std::ostringstream w;
    w << "every x and z lies within +-1 mm (largest " << max_xz
      << "): are they in metres? sensor_xz pairs must be in millimetres (x 1000)";
    throw InputError(name, "scans[*].profiles", w.str());
  }
  return out;
}

void AppendDouble(std::string* s, double v, int precision) {
  char buf[64];
  const auto r =
      precision < 0 ? std::to_chars(buf, buf + sizeof(buf), v)
                    : std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, precision);
  s->append(buf, r.ptr);
}

// The SAX reader's first error, or its content checked.
ScanSet FinishSax(ScansSax& sax, const std::string& name) {
  if (sax.error) throw *sax.error;
  return Finish(sax, name);
}

ScanSet ParseWithSax(const char* begin, const char* end, const std::string& name) {
  ScansSax sax(name);
  json::sax_parse(begin, end, &sax);
  return FinishSax(sax, name);
}

// The fast reader, and where it refuses (io/scans_simdjson.h) the SAX reader: its result or
// its message.
ScanSet ParseText(const FileText& text, const std::string& name) {
  {
    ScansContent content;
    if (ParseScansFast(text.data(), text.size(), &content)) return Finish(content, name);
  }
  return ParseWithSax(text.data(), text.data() + text.size(), name);
}

}  // namespace

ScanSet ReadScans(const std::string& path) {
  RefuseFolder(path);
  FileText text;
  if (text.Read(path, kScansTextPadding)) return ParseText(text, path);
  // Not a regular file (a pipe, a device): streamed through the SAX reader.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f)
    throw InputError(path, "", std::string("cannot be opened (") + std::strerror(errno) + ")");
  ScansSax sax(path);
  json::sax_parse(f.get(), &sax);
  return FinishSax(sax, path);
}

ScanSet ParseScans(const std::string& text, const std::string& name) {
  FileText padded;
  padded.Assign(text, kScansTextPadding);
  return ParseText(padded, name);
}

ScanSet ParseScansSax(const std::string& text, const std::string& name) {
  return ParseWithSax(text.data(), text.data() + text.size(), name);
}

std::vector<PoseReading> OtherPoseReadings(const ScanSet& scans) {
  PoseConvention stated = PoseConvention::kXyzFixedDeg;
  if (!FromString(scans.pose_convention, &stated)) return {};
  const int n = PoseNumbers(stated);
  for (const Scan& scan : scans.scans) {
    if (scan.pose_numbers.size() != scan.NumProfiles() * n) return {};
  }
  auto same = [](const std::vector<std::vector<Rigid3<double>>>& a,
                 const std::vector<std::vector<Rigid3<double>>>& b) {
    for (size_t k = 0; k < a.size(); ++k) {
      for (size_t i = 0; i < a[k].size(); ++i) {
        for (int e = 0; e < 9; ++e) {
          if (!(std::abs(a[k][i].R[e] - b[k][i].R[e]) <= 1e-9)) return false;
        }
      }
    }
    return true;
  };
  std::vector<std::vector<Rigid3<double>>> as_stated;
  for (const Scan& scan : scans.scans) as_stated.push_back(scan.base_from_flange);
  std::vector<PoseReading> out;
  for (PoseConvention c : AllPoseConventions()) {
    if (c == stated || PoseNumbers(c) != n) continue;
    PoseReading reading;
    reading.names.push_back(ToString(c));
    bool readable = true;
    double max_position = 0.0, max_angle = 0.0;
    for (const Scan& scan : scans.scans) {
      std::vector<Rigid3<double>> poses;
      for (size_t i = 0; i < scan.NumProfiles() && readable; ++i) {
        const double* p = scan.pose_numbers.data() + i * n;
        readable = CheckConventionPose(c, p).what.empty();
        for (int axis = 0; axis < 3; ++axis) {
          max_position = std::max(max_position, std::abs(p[PositionIndex(c, axis)]));
        }
        if (AnglesInDegrees(c)) {
          for (int j = 3; j < 6; ++j) max_angle = std::max(max_angle, std::abs(p[j]));
        }
        poses.push_back(RigidFromConvention(c, p));
      }
      reading.base_from_flange.push_back(std::move(poses));
    }
    if (!readable || !PoseUnitsDefect(max_position, max_angle).empty()) continue;
    if (same(reading.base_from_flange, as_stated)) continue;
    bool merged = false;
    for (PoseReading& earlier : out) {
      if (same(earlier.base_from_flange, reading.base_from_flange)) {
        earlier.names.push_back(ToString(c));
        merged = true;
        break;
      }
    }
    if (!merged) out.push_back(std::move(reading));
  }
  return out;
}

void WriteScans(const ScanSet& scans, std::ostream& out) {
  std::string s;
  s.reserve(1 << 20);
  s += "{\n\"format\": \"";
  s += kScansFormat;
  if (scans.SensorXz()) {
    s += "\",\n\"points\": \"sensor_xz\",\n\"image\": {";
  } else {
    s += "\",\n\"image\": {\"width\": " + std::to_string(scans.width);
    if (scans.height > 0) s += ", \"height\": " + std::to_string(scans.height);
  }
  PoseConvention convention = PoseConvention::kXyzFixedDeg;
  if (!FromString(scans.pose_convention, &convention)) {
    throw std::invalid_argument("WriteScans: unknown pose_convention \"" + scans.pose_convention +
                                "\" (known: " + Choices(convention) + ")");
  }
  s += "},\n\"pose_convention\": \"";
  s += ToString(convention);
  s += "\",\n\"scans\": [\n";
  for (size_t k = 0; k < scans.scans.size(); ++k) {
    const Scan& scan = scans.scans[k];
    s += "{\"id\": " + json(scan.id).dump() + ",\n\"poses\": [\n";
    // The numbers as the file gave them where the scan still holds them and they still give
    // its pose (a read file written back is then the same numbers: an angle of 359 deg stays
    // 359, not -1); converted from base_from_flange otherwise.
    const int n = PoseNumbers(convention);
    const bool as_read = scan.pose_numbers.size() == scan.NumProfiles() * n;
    for (size_t i = 0; i < scan.NumProfiles(); ++i) {
      RawPose numbers{};
      bool written = false;
      if (as_read) {
        std::copy(scan.pose_numbers.begin() + i * n, scan.pose_numbers.begin() + (i + 1) * n,
                  numbers.begin());
        const Rigid3<double> T = RigidFromConvention(convention, numbers.data());
        written = true;
        for (int e = 0; e < 9 && written; ++e) {
          written = std::abs(T.R[e] - scan.base_from_flange[i].R[e]) <= 1e-12;
        }
        for (int e = 0; e < 3 && written; ++e) {
          written = T.t[e] == scan.base_from_flange[i].t[e];
        }
      }
      if (!written) ConventionFromRigid(convention, scan.base_from_flange[i], numbers.data());
      s += "[";
      for (int j = 0; j < PoseNumbers(convention); ++j) {
        if (j) s += ", ";
        AppendDouble(&s, numbers[j], -1);  // shortest exact round trip of the number
      }
      s += i + 1 < scan.NumProfiles() ? "],\n" : "]\n";
    }
    s += "],\n\"profiles\": [\n";
    for (size_t i = 0; i < scan.NumProfiles() && scans.SensorXz(); ++i) {
      s += "[";
      for (uint32_t k = scan.point_begin[i]; k < scan.point_begin[i + 1]; ++k) {
        s += k > scan.point_begin[i] ? ",[" : "[";
        AppendDouble(&s, scan.x[k], 6);  // 1 nm
        s += ",";
        AppendDouble(&s, scan.v[k], 6);
        s += "]";
      }
      s += i + 1 < scan.NumProfiles() ? "],\n" : "]\n";
      if (s.size() > (1 << 20)) {
        out << s;
        s.clear();
      }
    }
    for (size_t i = 0; i < scan.NumProfiles() && !scans.SensorXz(); ++i) {
      const double* row = scan.Profile(i, scans.width);
      s += "[";
      for (int u = 0; u < scans.width; ++u) {
        if (u) s += ",";
        if (std::isnan(row[u])) {
          s += "null";
        } else {
          AppendDouble(&s, row[u], 6);  // 1e-6 px: 4e-7 mm of depth
        }
      }
      s += i + 1 < scan.NumProfiles() ? "],\n" : "]\n";
      if (s.size() > (1 << 20)) {
        out << s;
        s.clear();
      }
    }
    s += k + 1 < scans.scans.size() ? "]},\n" : "]}\n";
  }
  s += "]\n}\n";
  out << s;
}

void WriteScansFile(const ScanSet& scans, const std::string& path) {
  WriteFileAtomically(path, [&](std::ostream& out) { WriteScans(scans, out); });
}

}  // namespace lpcal
