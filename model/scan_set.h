// Scans of the reference plate as the profilometer and the robot record them
// (the in-memory form of `lpcal-scans/1`, docs/formats.md).
#ifndef LPCAL_MODEL_SCAN_SET_H_
#define LPCAL_MODEL_SCAN_SET_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace lpcal {

using Pose6 = std::array<double, 6>;  // x, y, z [mm], rx, ry, rz [deg], xyz_fixed_deg

struct Scan {
  std::string id;
  // base_from_flange for each profile, in recording order.
  std::vector<Pose6> poses;
  // Row-major profiles x width: the sub-pixel row v of the line in column u; NaN where no
  // line was detected.
  std::vector<double> v;

  size_t NumProfiles() const { return poses.size(); }
  const double* Profile(size_t i, int width) const { return v.data() + i * width; }
  double* Profile(size_t i, int width) { return v.data() + i * width; }
};

struct ScanSet {
  int width = 0;   // image width in pixels (columns u = 0 .. width-1)
  int height = 0;  // image height, 0 when the file does not say
  std::vector<Scan> scans;

  size_t NumProfiles() const {
    size_t n = 0;
    for (const Scan& s : scans) n += s.NumProfiles();
    return n;
  }
  size_t NumPoints() const {
    size_t n = 0;
    for (const Scan& s : scans) {
      for (double v : s.v) n += std::isnan(v) ? 0 : 1;
    }
    return n;
  }
};

}  // namespace lpcal

#endif  // LPCAL_MODEL_SCAN_SET_H_
