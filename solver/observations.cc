#include "solver/observations.h"

#include <glog/logging.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

namespace lpcal {

Observations BuildObservations(const ScanSet& scans, const ClipOptions& clip,
                               const ReductionOptions& reduction) {
  CHECK_GE(reduction.dN, 1);
  CHECK_GE(reduction.dM, 1);
  Observations obs;
  obs.sensor_xz = scans.SensorXz();
  const int W = scans.width;
  const int u_begin = clip.left_columns, u_end = W - clip.right_columns;
  // Room for every point first (an upper bound: image_v's undetected columns are not kept):
  // grown by doubling, the arrays would touch twice their memory in fresh pages.
  size_t bound = 0, profiles = 0;
  for (const Scan& scan : scans.scans) {
    const int n = static_cast<int>(scan.NumProfiles());
    for (int i = clip.first_profiles; i < n - clip.last_profiles; i += reduction.dM) {
      const long columns = obs.sensor_xz
                               ? static_cast<long>(scan.point_begin[i + 1]) - scan.point_begin[i] -
                                     clip.left_columns - clip.right_columns
                               : u_end - u_begin;
      bound += columns > 0 ? static_cast<size_t>((columns + reduction.dN - 1) / reduction.dN) : 0;
      ++profiles;
    }
  }
  obs.v.reserve(bound);
  if (obs.sensor_xz) {
    obs.x.reserve(bound);
  } else {
    obs.u.reserve(bound);
  }
  obs.profiles.reserve(profiles);
  for (size_t s = 0; s < scans.scans.size(); ++s) {
    const Scan& scan = scans.scans[s];
    const int n = static_cast<int>(scan.NumProfiles());
    const int p_begin = clip.first_profiles, p_end = n - clip.last_profiles;
    for (int i = p_begin; i < p_end; i += reduction.dM) {
      ProfileObservation po;
      po.base_from_flange = scan.base_from_flange[i];
      po.begin = static_cast<uint32_t>(obs.v.size());
      po.scan = static_cast<int>(s);
      po.profile = i;
      if (obs.sensor_xz) {
        const long first = scan.point_begin[i] + clip.left_columns;
        const long last = static_cast<long>(scan.point_begin[i + 1]) - clip.right_columns;
        for (long k = first; k < last; k += reduction.dN) {
          obs.x.push_back(scan.x[k]);
          obs.v.push_back(scan.v[k]);
        }
      } else {
        const double* row = scan.Profile(i, W);
        for (int u = u_begin; u < u_end; u += reduction.dN) {
          if (std::isnan(row[u])) continue;
          obs.u.push_back(static_cast<uint16_t>(u));
          obs.v.push_back(row[u]);
        }
      }
      po.end = static_cast<uint32_t>(obs.v.size());
      if (po.end > po.begin) obs.profiles.push_back(po);
    }
  }
  return obs;
}

int ResolveThreads(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void ParallelFor(size_t n, int threads, const std::function<void(size_t, size_t)>& fn,
                 size_t chunk) {
  const size_t kChunk = std::max<size_t>(1, chunk);
  const size_t chunks = (n + kChunk - 1) / kChunk;
  threads = ResolveThreads(threads);
  threads = static_cast<int>(std::min<size_t>(threads, std::max<size_t>(1, chunks)));
  std::atomic<size_t> next{0};
  auto worker = [&]() {
    for (size_t c = next++; c < chunks; c = next++) fn(c * kChunk, std::min(n, (c + 1) * kChunk));
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace lpcal
