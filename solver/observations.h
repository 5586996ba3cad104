// The detected points a calibration uses, flattened: the paper's clipping and ΔN x ΔM
// reduction applied, one entry per profile with its robot pose (base_from_flange).
#ifndef LPCAL_SOLVER_OBSERVATIONS_H_
#define LPCAL_SOLVER_OBSERVATIONS_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "model/pose.h"
#include "model/scan_set.h"
#include "solver/calibration_options.h"

namespace lpcal {

struct ProfileObservation {
  Rigid3<double> base_from_flange;
  uint32_t begin = 0, end = 0;  // range in Observations::u / v
  int scan = 0;
  int profile = 0;  // index within its scan
};

// Point i is (u[i], v[i]) for image_v scans (u the column), (x[i], v[i]) = (x, z) for
// sensor_xz scans (model/scan_set.h); A(i) is its first coordinate either way.
struct Observations {
  bool sensor_xz = false;
  std::vector<uint16_t> u;  // image_v
  std::vector<double> x;    // sensor_xz
  std::vector<double> v;
  std::vector<ProfileObservation> profiles;  // only profiles with at least one point
  size_t NumPoints() const { return v.size(); }
  double A(size_t i) const { return sensor_xz ? x[i] : static_cast<double>(u[i]); }
};

// sensor_xz scans: clip.left_columns / right_columns drop that many pairs from either end of
// each profile, and reduction.dN keeps every dN-th pair.
Observations BuildObservations(const ScanSet& scans, const ClipOptions& clip,
                               const ReductionOptions& reduction);

// `threads`, or all cores when it is <= 0 (at least 1).
int ResolveThreads(int threads);

// Runs fn(begin, end) over [0, n) in fixed chunks on `threads` threads (0: all cores).
// The chunking does not depend on the thread count, so per-chunk results are deterministic.
// `chunk`: items per chunk (a few large items, e.g. the scans: 1).
void ParallelFor(size_t n, int threads, const std::function<void(size_t, size_t)>& fn,
                 size_t chunk = 64);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_OBSERVATIONS_H_
