#include "solver/detection_noise.h"

#include <ceres/jet.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "model/transform_chain.h"
#include "solver/deviation.h"

namespace lpcal {

void AppendSecondDifferences(std::vector<std::pair<double, double>> points,
                             std::vector<double>* d) {
  std::sort(points.begin(), points.end());
  for (size_t k = 2; k < points.size(); ++k) {
    const auto& [a0, q0] = points[k - 2];
    const auto& [a1, q1] = points[k - 1];
    const auto& [a2, q2] = points[k];
    const double h1 = a1 - a0, h2 = a2 - a1;
    if (!(h1 > 0.0 && h2 > 0.0) || h2 > 3.0 * h1 || h1 > 3.0 * h2) continue;
    const double norm = std::sqrt(h2 * h2 + (h1 + h2) * (h1 + h2) + h1 * h1);
    d->push_back((h2 * q0 - (h1 + h2) * q1 + h1 * q2) / norm);
  }
}

DetectionNoise MeasureDetectionNoise(const Observations& obs, const ParamVector& values,
                                     const PlateGeometry& plate, int threads, int profile_stride) {
  CHECK_GE(profile_stride, 1);
  using J1 = ceres::Jet<double, 1>;
  using J2 = ceres::Jet<double, 2>;
  // The chain in double per profile, the Jet only on v (the slope de/dv).
  const double* intr = values.data() + kIntrinsicOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  const GrooveTable table(plate);
  std::vector<std::vector<double>> per_profile(obs.profiles.size());
  ParallelFor(obs.profiles.size(), threads, [&](size_t begin, size_t end) {
    std::vector<std::pair<double, double>> flat;
    for (size_t k = begin; k < end; ++k) {
      if (k % static_cast<size_t>(profile_stride) != 0) continue;
      const ProfileObservation& po = obs.profiles[k];
      const Rigid3<double> T = PlateFromSensor(values.data() + kHandEyeOffset,
                                               values.data() + kPlateOffset, po.base_from_flange);
      flat.clear();
      for (uint32_t i = po.begin; i < po.end; ++i) {
        J1 ps[3], p[3];
        SensorPointOf(obs.sensor_xz, intr, trig, J1(obs.A(i)), J1(obs.v[i], 0), ps);
        for (int r = 0; r < 3; ++r) {
          p[r] = T.R[3 * r] * ps[0] + T.R[3 * r + 1] * ps[1] + T.R[3 * r + 2] * ps[2] + T.t[r];
        }
        if (!plate.Contains(p[0].a, p[1].a)) continue;
        const J2 h = PlateHeight(plate, table, J2(p[0].a, 0), J2(p[1].a, 1), 0.0);
        if (h.a != 0.0 || h.v[0] != 0.0 || h.v[1] != 0.0) continue;  // a groove's wall or floor
        const J1 e = J1(h.a) - p[2];
        if (!(std::abs(e.v[0]) > 0.0) || !std::isfinite(e.a)) continue;
        flat.emplace_back(obs.A(i), e.a / e.v[0]);
      }
      AppendSecondDifferences(flat, &per_profile[k]);
    }
  });
  std::vector<double> d;
  for (const std::vector<double>& p : per_profile) d.insert(d.end(), p.begin(), p.end());
  DetectionNoise n;
  n.triplets = d.size();
  n.sigma_v = d.empty() ? std::nan("") : RobustSigma(std::move(d));
  return n;
}

}  // namespace lpcal
