// What the two readers of `lpcal-scans/1` (io/scans_io.h) take from a file before it is
// checked and turned into a ScanSet: the top-level fields and, per scan, its id, its poses'
// numbers and its profiles' values (image_v) or pairs (sensor_xz), row by row, exactly as the
// file gives them. Both nlohmann's SAX reader (scans_io.cc) and the simdjson reader
// (io/scans_simdjson.h) fill it; one check (scans_io.cc, Finish) turns it into the ScanSet,
// so that what a file means and every message about its content are one code's.
// Internal to io/ (not installed).
#ifndef LPCAL_IO_SCANS_CONTENT_H_
#define LPCAL_IO_SCANS_CONTENT_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/pose_convention.h"

namespace lpcal {

// One pose as the file gives it: the numbers of its pose_convention (io/pose_convention.h);
// numbers beyond kMaxPoseNumbers are counted (pose_lengths) but not kept.
using RawPose = std::array<double, kMaxPoseNumbers>;

struct ScanBuild {
  std::string id;
  bool has_id = false, has_poses = false, has_profiles = false;
  std::vector<RawPose> poses;
  std::vector<double> values;         // all profile values, row after row (image_v; null: NaN)
  std::vector<double> xs, zs;         // all pairs, row after row (sensor_xz)
  std::vector<uint32_t> row_lengths;  // per profile row: values or pairs
  bool has_values = false, has_pairs = false;
  int pair_length = 0;               // numbers in the pair being read
  std::vector<size_t> pose_lengths;  // per pose row
};

struct ScansContent {
  std::string format;
  bool has_format = false, has_image = false, has_scans = false, has_width = false;
  std::string pose_convention = "xyz_fixed_deg";
  std::string points = "image_v";
  long long width = 0, height = 0;
  std::vector<ScanBuild> scans;
};

}  // namespace lpcal

#endif  // LPCAL_IO_SCANS_CONTENT_H_
