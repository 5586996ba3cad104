#include "solver/data_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/pose.h"
#include "model/transform_chain.h"

namespace lpcal {

std::vector<DataProblem> CalibrationDataErrors(const ScanSet& scans,
                                               const CalibrationOptions& options) {
  std::vector<DataProblem> out;
  if (scans.scans.size() < 2) {
    out.push_back({"scans", "holds " + std::to_string(scans.scans.size()) +
                                " scan: a calibration needs scans of the plate from several robot "
                                "orientations (the paper uses 15)"});
  }
  CalibrationOptions adapted = options;
  if (const std::optional<DataProblem> p = AdaptToScans(scans, &adapted)) out.push_back(*p);
  if (scans.SensorXz()) return out;
  const double cu = adapted.values[kCU], cv = adapted.values[kCV];
  if (cu < 0.0 || cu > scans.width - 1) {
    std::ostringstream w;
    w << "cU = " << cu << " px lies outside the image columns [0, " << scans.width - 1 << "]";
    out.push_back({"parameters.cU", w.str()});
  }
  if (scans.height > 0 && (cv < 0.0 || cv > scans.height - 1)) {
    std::ostringstream w;
    w << "cV = " << cv << " px lies outside the image rows [0, " << scans.height - 1 << "]";
    out.push_back({"parameters.cV", w.str()});
  }
  return out;
}

bool AppliesToPointForm(int param, PointForm form) {
  const bool camera = param < kNumCameraIntrinsics;
  const bool scale = param == kSX || param == kSZ;
  return form == PointForm::kSensorXz ? !camera : !scale;
}

std::optional<DataProblem> AdaptToPointForm(PointForm form, CalibrationOptions* options) {
  for (int i = 0; i < kNumParams; ++i) {
    if (AppliesToPointForm(i, form) || !options->optimize[i] || !options->optimize_stated[i]) {
      continue;
    }
    const std::string what =
        form == PointForm::kSensorXz
            ? "is free, but sensor_xz scans have no camera model (f ... dV; the sensor's "
              "factory calibration stands in for it, sx and sz correct its scale): set "
              "\"optimize\": false or leave the parameter out (lpcal init-config --points "
              "sensor_xz writes such a configuration)"
            : "is free, but the scale corrections sx, sz apply to sensor_xz scans only (these "
              "are image_v scans): set \"optimize\": false or leave it out";
    return DataProblem{std::string("parameters.") + ParamName(i), what};
  }
  for (int i = 0; i < kNumParams; ++i) {
    if (!AppliesToPointForm(i, form)) options->optimize[i] = false;
  }
  return std::nullopt;
}

std::optional<DataProblem> AdaptToScans(const ScanSet& scans, CalibrationOptions* options) {
  if (std::optional<DataProblem> p = AdaptToPointForm(scans.points, options)) return p;
  if (scans.SensorXz()) return std::nullopt;
  if (options->value_left_out[kCU] && scans.width > 0) {
    options->values[kCU] = 0.5 * (scans.width - 1);
    options->value_left_out[kCU] = false;
  }
  if (options->value_left_out[kCV] && scans.height > 0) {
    options->values[kCV] = 0.5 * (scans.height - 1);
    options->value_left_out[kCV] = false;
  }
  return std::nullopt;
}

double OrientationSpreadDeg(const ScanSet& scans) {
  const Rigid3<double>* first = nullptr;
  double spread = 0.0;
  for (const Scan& scan : scans.scans) {
    for (const Rigid3<double>& r : scan.base_from_flange) {
      if (!first) {
        first = &r;
        continue;
      }
      const Rigid3<double>& r0 = *first;
      // trace(R_0^T R) = 1 + 2 cos(angle).
      double trace = 0.0;
      for (int i = 0; i < 9; ++i) trace += r0.R[i] * r.R[i];
      const double c = std::clamp(0.5 * (trace - 1.0), -1.0, 1.0);
      spread = std::max(spread, std::acos(c) / kDegToRad);
    }
  }
  return spread;
}

Coverage PlateCoverage(const Observations& obs, const ParamVector& params,
                       const PlateGeometry& plate, int threads) {
  const double* intr = params.data() + kIntrinsicOffset;
  const double* he = params.data() + kHandEyeOffset;
  const double* pl = params.data() + kPlateOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  std::vector<size_t> on(obs.profiles.size(), 0);
  ParallelFor(obs.profiles.size(), threads, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      const ProfileObservation& po = obs.profiles[j];
      const Rigid3<double> plate_from_sensor = PlateFromSensor(he, pl, po.base_from_flange);
      for (uint32_t i = po.begin; i < po.end; ++i) {
        double p[3];
        SensorPointOf(obs.sensor_xz, intr, trig, obs.A(i), obs.v[i], p);
        Apply(plate_from_sensor, p, p);
        if (std::isfinite(p[0]) && plate.Contains(p[0], p[1])) ++on[j];
      }
    }
  });
  Coverage c;
  c.total = obs.NumPoints();
  for (size_t n : on) c.on_plate += n;
  return c;
}

double PointSpacingAlongLineMm(const Observations& obs, const ParamVector& params) {
  const double* intr = params.data() + kIntrinsicOffset;
  const SensorTrig<double> trig = SensorTrigOf(intr);
  std::vector<double> along;
  // At most ~18,000 neighbour pairs (9 from each of ~2,000 profiles): a median needs no more.
  const size_t step = std::max<size_t>(1, obs.profiles.size() / 2000);
  for (size_t k = 0; k < obs.profiles.size(); k += step) {
    const ProfileObservation& p = obs.profiles[k];
    double prev[3] = {0.0, 0.0, 0.0};
    for (uint32_t i = p.begin; i < p.end && i < p.begin + 10; ++i) {
      double q[3];
      SensorPointOf(obs.sensor_xz, intr, trig, obs.A(i), obs.v[i], q);
      if (i > p.begin) along.push_back(std::hypot(q[0] - prev[0], q[1] - prev[1], q[2] - prev[2]));
      std::copy(q, q + 3, prev);
    }
  }
  if (along.empty()) return 0.0;
  std::nth_element(along.begin(), along.begin() + along.size() / 2, along.end());
  return along[along.size() / 2];
}

}  // namespace lpcal
