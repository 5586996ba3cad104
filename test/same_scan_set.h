// Two ScanSets the same to the bit: what two readers of one file must agree on (the fast and
// the SAX reader of lpcal-scans/1, io/scans_simdjson.h). NaN (no point) equals NaN; +0 and -0
// differ. Returns the first difference, empty when there is none.
#ifndef LPCAL_TEST_SAME_SCAN_SET_H_
#define LPCAL_TEST_SAME_SCAN_SET_H_

#include <cstring>
#include <string>
#include <vector>

#include "model/scan_set.h"

namespace lpcal {

inline bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (a != a && b != b);
}

inline bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!SameBits(a[i], b[i])) return false;
  }
  return true;
}

inline std::string ScanSetDifference(const ScanSet& a, const ScanSet& b) {
  if (a.points != b.points || a.width != b.width || a.height != b.height ||
      a.pose_convention != b.pose_convention || a.scans.size() != b.scans.size())
    return "the set's fields or its number of scans";
  for (size_t k = 0; k < a.scans.size(); ++k) {
    const Scan& s = a.scans[k];
    const Scan& t = b.scans[k];
    const std::string at = "scan " + std::to_string(k) + ": ";
    if (s.id != t.id) return at + "id";
    if (s.NumProfiles() != t.NumProfiles()) return at + "number of profiles";
    for (size_t i = 0; i < s.NumProfiles(); ++i) {
      for (int e = 0; e < 9; ++e) {
        if (!SameBits(s.base_from_flange[i].R[e], t.base_from_flange[i].R[e])) return at + "pose R";
      }
      for (int e = 0; e < 3; ++e) {
        if (!SameBits(s.base_from_flange[i].t[e], t.base_from_flange[i].t[e])) return at + "pose t";
      }
    }
    if (!SameBits(s.pose_numbers, t.pose_numbers)) return at + "pose numbers";
    if (!SameBits(s.v, t.v)) return at + "v";
    if (!SameBits(s.x, t.x)) return at + "x";
    if (s.point_begin != t.point_begin) return at + "point_begin";
  }
  return "";
}

}  // namespace lpcal

#endif  // LPCAL_TEST_SAME_SCAN_SET_H_
