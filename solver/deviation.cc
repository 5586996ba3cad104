#include "solver/deviation.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "model/transform_chain.h"

namespace lpcal {

std::vector<double> PlateResiduals(const Observations& obs, const ParamVector& params,
                                   const PlateGeometry& plate, const PlateSurface& surface,
                                   int threads, int profile_stride) {
  CHECK_GE(profile_stride, 1);
  // Output offsets of the selected profiles, so that threads write disjoint slots in order.
  const size_t n_selected = (obs.profiles.size() + profile_stride - 1) / profile_stride;
  std::vector<size_t> offset(n_selected + 1, 0);
  for (size_t j = 0; j < n_selected; ++j) {
    const ProfileObservation& po = obs.profiles[j * profile_stride];
    offset[j + 1] = offset[j] + (po.end - po.begin);
  }
  std::vector<double> e(offset[n_selected]);
  const double* intr = params.data() + kIntrinsicOffset;
  const double* he = params.data() + kHandEyeOffset;
  const double* pl = params.data() + kPlateOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  const GrooveTable table(plate);
  ParallelFor(n_selected, threads, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      const ProfileObservation& po = obs.profiles[j * profile_stride];
      const Rigid3<double> plate_from_sensor = PlateFromSensor(he, pl, po.base_from_flange);
      double* out = e.data() + offset[j];
      for (uint32_t i = po.begin; i < po.end; ++i) {
        double p[3];
        SensorPointOf(obs.sensor_xz, intr, trig, obs.A(i), obs.v[i], p);
        Apply(plate_from_sensor, p, p);
        *out++ = PlateDeviation(plate, table, p, surface);
      }
    }
  });
  return e;
}

GatedSum GatedSquares(const Observations& obs, const ParamVector& params,
                      const PlateGeometry& plate, double threshold, int threads,
                      const PlateSurface& surface) {
  const size_t n = obs.profiles.size();
  std::vector<double> sums(n, 0.0);
  std::vector<uint32_t> counts(n, 0);
  const double* intr = params.data() + kIntrinsicOffset;
  const double* he = params.data() + kHandEyeOffset;
  const double* pl = params.data() + kPlateOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  const GrooveTable table(plate);
  ParallelFor(n, threads, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      const ProfileObservation& po = obs.profiles[j];
      const Rigid3<double> plate_from_sensor = PlateFromSensor(he, pl, po.base_from_flange);
      double sum = 0.0;
      uint32_t count = 0;
      for (uint32_t i = po.begin; i < po.end; ++i) {
        double p[3];
        SensorPointOf(obs.sensor_xz, intr, trig, obs.A(i), obs.v[i], p);
        Apply(plate_from_sensor, p, p);
        const double e = PlateDeviation(plate, table, p, surface);
        if (std::abs(e) < threshold) {
          sum += e * e;
          ++count;
        }
      }
      sums[j] = sum;
      counts[j] = count;
    }
  });
  GatedSum out;
  for (size_t j = 0; j < n; ++j) {
    out.sum_sq += sums[j];
    out.accepted += counts[j];
  }
  return out;
}

double RobustSigma(std::vector<double> e) {
  if (e.empty()) return 0.0;
  for (double& x : e) x = std::abs(x);
  const size_t mid = e.size() / 2;
  std::nth_element(e.begin(), e.begin() + mid, e.end());
  return 1.4826 * e[mid];
}

DevSummary GatedDev(const std::vector<double>& residuals, const GateOptions& gate) {
  DevSummary out;
  double threshold = gate.max_dz_mm;
  size_t previous = static_cast<size_t>(-1);
  for (int it = 0; it < 100; ++it) {
    double sum = 0.0;
    size_t n = 0;
    for (double e : residuals) {
      if (std::abs(e) < threshold) {
        sum += e * e;
        ++n;
      }
    }
    out.accepted = n;
    out.rejected = residuals.size() - n;
    out.gate_mm = threshold;
    out.dev_mm = n > 0 ? std::sqrt(sum / n) : std::nan("");
    if (n == 0 || n == previous) break;
    previous = n;
    threshold = std::min(gate.max_dz_mm, gate.max_dzf * out.dev_mm);
  }
  if (out.accepted > 0) {
    const Moments m = MomentsWithin(residuals, out.gate_mm);
    out.mean_mm = m.mean;
    out.std_mm = m.std;
    out.skewness = m.skewness;
    out.kurtosis = m.kurtosis;
  }
  return out;
}

Moments MomentsWithin(const std::vector<double>& e, double gate) {
  Moments m;
  double s1 = 0.0;
  for (double x : e) {
    if (std::abs(x) < gate) {
      s1 += x;
      ++m.count;
    }
  }
  if (m.count == 0) return m;
  const double n = static_cast<double>(m.count);
  m.mean = s1 / n;
  double m2 = 0.0, m3 = 0.0, m4 = 0.0;
  for (double x : e) {
    if (!(std::abs(x) < gate)) continue;
    const double c = x - m.mean, c2 = c * c;
    m2 += c2;
    m3 += c2 * c;
    m4 += c2 * c2;
  }
  m2 /= n;
  m.std = std::sqrt(m2);
  m.skewness = m2 > 0.0 ? (m3 / n) / std::pow(m2, 1.5) : 0.0;
  m.kurtosis = m2 > 0.0 ? (m4 / n) / (m2 * m2) : 0.0;
  return m;
}

DevSummary ExactDev(const Observations& obs, const ParamVector& params,
                    const CalibrationOptions& options, int profile_stride) {
  return GatedDev(PlateResiduals(obs, params, options.plate, PlateSurface(), options.lm.threads,
                                 profile_stride),
                  options.gate);
}

}  // namespace lpcal
