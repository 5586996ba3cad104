// libFuzzer target for the lpcal-scans/1 reader (io/scans_io.h).
//
// Property: any byte string either parses into a ScanSet or throws InputError; nothing else
// (no crash, no other exception, no sanitizer report). A set that parses is written back and
// read again, and must come back the same: ids, poses and detections exactly, v to the
// writer's 6 decimals (docs/formats.md). And the reader in use (simdjson's, io/scans_simdjson.h,
// with nlohmann's SAX reader where it refuses) agrees with the SAX reader alone: the same
// message, or the same set to the bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "io/input_error.h"
#include "io/scans_io.h"
#include "test/same_scan_set.h"

namespace {

// NaN = no point; v is written with 6 decimals: within half a unit of the last, plus the
// rounding of a double of that magnitude.
bool SameValue(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= 5e-7 + 1e-15 * std::abs(a);
}

bool Same(const lpcal::ScanSet& a, const lpcal::ScanSet& b) {
  if (a.width != b.width || a.height != b.height || a.scans.size() != b.scans.size()) return false;
  for (size_t k = 0; k < a.scans.size(); ++k) {
    const lpcal::Scan& s = a.scans[k];
    const lpcal::Scan& t = b.scans[k];
    if (s.id != t.id || s.NumProfiles() != t.NumProfiles() || s.v.size() != t.v.size())
      return false;
    for (size_t i = 0; i < s.NumProfiles(); ++i) {
      // Translations round-trip exactly; rotations through three angles, to a few ulps.
      const lpcal::Rigid3<double>& p = s.base_from_flange[i];
      const lpcal::Rigid3<double>& q = t.base_from_flange[i];
      for (int j = 0; j < 3; ++j) {
        if (p.t[j] != q.t[j]) return false;
      }
      for (int j = 0; j < 9; ++j) {
        if (!(std::abs(p.R[j] - q.R[j]) <= 1e-14)) return false;
      }
    }
    for (size_t i = 0; i < s.v.size(); ++i) {
      if (!SameValue(s.v[i], t.v[i])) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lpcal::ScanSet scans, sax;
  std::string error, sax_error;
  try {
    sax = lpcal::ParseScansSax(text, "fuzz.json");
  } catch (const lpcal::InputError& e) {
    sax_error = e.what();
  }
  try {
    scans = lpcal::ParseScans(text, "fuzz.json");
  } catch (const lpcal::InputError& e) {
    error = e.what();
  }
  if (error != sax_error) std::abort();  // the readers differ on what is wrong
  if (!error.empty()) return 0;  // a clear message: the expected outcome for almost every input
  if (!lpcal::ScanSetDifference(scans, sax).empty()) std::abort();  // they read it differently
  std::ostringstream out;
  lpcal::WriteScans(scans, out);
  const lpcal::ScanSet again = lpcal::ParseScans(out.str(), "rewritten.json");
  if (!Same(scans, again)) std::abort();  // the writer lost or changed something
  return 0;
}
