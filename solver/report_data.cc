#include "solver/report_data.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/deviation.h"

namespace lpcal {

BinnedDeviation BinDeviation(const std::vector<double>& x, const std::vector<double>& e,
                             const std::vector<bool>& accepted) {
  CHECK_EQ(x.size(), e.size());
  CHECK_EQ(x.size(), accepted.size());
  BinnedDeviation b;
  double lo = 1e300, hi = -1e300;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!accepted[i]) continue;
    lo = std::min(lo, x[i]);
    hi = std::max(hi, x[i]);
  }
  if (!(hi >= lo)) return b;
  b.x0 = lo;
  b.width = std::max(hi - lo, 1e-9) / kStructureBins * (1.0 + 1e-9);  // hi in the last bin
  std::vector<double> sum(kStructureBins, 0.0), sum2(kStructureBins, 0.0);
  b.count.assign(kStructureBins, 0);
  for (size_t i = 0; i < x.size(); ++i) {
    if (!accepted[i]) continue;
    const int k = std::clamp(static_cast<int>((x[i] - lo) / b.width), 0, kStructureBins - 1);
    sum[k] += e[i];
    sum2[k] += e[i] * e[i];
    ++b.count[k];
  }
  b.mean.assign(kStructureBins, std::nan(""));
  b.std.assign(kStructureBins, std::nan(""));
  for (int k = 0; k < kStructureBins; ++k) {
    const double n = static_cast<double>(b.count[k]);
    if (n > 0) b.mean[k] = sum[k] / n;
    if (n > 1) b.std[k] = std::sqrt(std::max(0.0, (sum2[k] - n * b.mean[k] * b.mean[k]) / (n - 1)));
  }
  return b;
}

ReportData BuildReportData(const ScanSet& scans, const ParamVector& values,
                           const PlateGeometry& plate, double gate_mm, double cell_mm, int bins) {
  CHECK_GT(cell_mm, 0.0);
  CHECK_GE(bins, 3);
  ReportData d;
  d.points = Reconstruct(scans, values, Frame::kPlate);
  d.deviation.resize(d.points.size());
  d.accepted.resize(d.points.size());
  const double gate =
      std::isfinite(gate_mm) && gate_mm > 0.0 ? gate_mm : std::numeric_limits<double>::infinity();
  const GrooveTable table(plate);
  for (size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i].p;
    d.deviation[i] = ExactPlateHeight(plate, table, p[0], p[1]) - p[2];
    d.accepted[i] = std::abs(d.deviation[i]) < gate;  // false for NaN and infinity
  }
  DeviationStats& st = d.stats;
  const Moments moments = MomentsWithin(d.deviation, gate);
  st.points = moments.count;
  st.rejected = d.points.size() - moments.count;
  if (st.points == 0) return d;
  st.mean = moments.mean;
  st.std = moments.std;
  st.skewness = moments.skewness;
  st.kurtosis = moments.kurtosis;
  const double half = 4.0 * std::max(st.std, 1e-9);
  st.bin_low = st.mean - half;
  st.bin_width = 2.0 * half / bins;
  st.counts.assign(bins, 0);
  // The map: cells over the footprint.
  DeviationMap& m = d.map;
  m.cell_mm = cell_mm;
  // Over the part of the footprint the accepted points cover, whole cells from the plate's
  // centre (so that a cell's edges fall on whole millimetres of {R}).
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i].p;
    if (!d.accepted[i] || !plate.Contains(p[0], p[1])) continue;
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  if (hi[0] < lo[0]) {  // no accepted point on the footprint: the whole footprint
    lo[0] = -0.5 * plate.length_x;
    hi[0] = 0.5 * plate.length_x;
    lo[1] = -0.5 * plate.width_y;
    hi[1] = 0.5 * plate.width_y;
  }
  m.x0 = std::floor(lo[0] / cell_mm) * cell_mm;
  m.y0 = std::floor(lo[1] / cell_mm) * cell_mm;
  m.nx = std::max(1, static_cast<int>(std::ceil((hi[0] - m.x0) / cell_mm)));
  m.ny = std::max(1, static_cast<int>(std::ceil((hi[1] - m.y0) / cell_mm)));
  std::vector<double> sum(static_cast<size_t>(m.nx) * m.ny, 0.0);
  std::vector<uint32_t> count(sum.size(), 0);
  for (size_t i = 0; i < d.points.size(); ++i) {
    if (!d.accepted[i]) continue;
    const double e = d.deviation[i];
    const int b = static_cast<int>(std::floor((e - st.bin_low) / st.bin_width));
    ++st.counts[std::clamp(b, 0, bins - 1)];
    const int ix = static_cast<int>(std::floor((d.points[i].p[0] - m.x0) / cell_mm));
    const int iy = static_cast<int>(std::floor((d.points[i].p[1] - m.y0) / cell_mm));
    if (ix < 0 || iy < 0 || ix >= m.nx || iy >= m.ny) continue;
    const size_t k = static_cast<size_t>(iy) * m.nx + ix;
    sum[k] += e;
    ++count[k];
  }
  m.mean.resize(sum.size());
  for (size_t k = 0; k < sum.size(); ++k) m.mean[k] = count[k] ? sum[k] / count[k] : std::nan("");
  d.sensor_xz = scans.SensorXz();
  std::vector<double> u(d.points.size()), v(u.size()), range(u.size());
  for (size_t i = 0; i < d.points.size(); ++i) {
    u[i] = d.points[i].u;
    v[i] = d.points[i].v;
    range[i] = d.points[i].range_mm;
  }
  d.by_u = BinDeviation(u, d.deviation, d.accepted);
  d.by_v = BinDeviation(v, d.deviation, d.accepted);
  d.by_range = BinDeviation(range, d.deviation, d.accepted);
  d.per_scan.assign(scans.scans.size(), ScanDeviation{});
  std::vector<double> sum_e(scans.scans.size(), 0.0), sum_e2(sum_e.size(), 0.0),
      sum_r(sum_e.size(), 0.0);
  for (size_t i = 0; i < d.points.size(); ++i) {
    if (!d.accepted[i]) continue;
    const size_t s = static_cast<size_t>(d.points[i].scan);
    sum_e[s] += d.deviation[i];
    sum_e2[s] += d.deviation[i] * d.deviation[i];
    sum_r[s] += d.points[i].range_mm;
    ++d.per_scan[s].points;
  }
  for (size_t s = 0; s < d.per_scan.size(); ++s) {
    ScanDeviation& sd = d.per_scan[s];
    const double n = static_cast<double>(sd.points);
    sd.mean = n > 0 ? sum_e[s] / n : std::nan("");
    sd.std = n > 1 ? std::sqrt(std::max(0.0, (sum_e2[s] - n * sd.mean * sd.mean) / (n - 1)))
                   : std::nan("");
    sd.range_mm = n > 0 ? sum_r[s] / n : std::nan("");
  }
  return d;
}

}  // namespace lpcal
