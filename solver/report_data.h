// What the calibration report shows about the deviations (tools' `report`, io/report_html.h):
// every detected point through the calibration into the plate frame {R}, its deviation from
// the exact plate e = Ref(X_R, Y_R) - Z_R, and from the points the outlier gate accepts:
//   moments       mean, std, skewness  g1 = m3 / m2^1.5, kurtosis  b2 = m4 / m2^2 (3 for a
//                 Gaussian: the paper's check that what is left is noise)
//   histogram     `bins` equal bins over +-4 std about the mean (points beyond in the end bins)
//   deviation map the mean e in cells of cell_mm x cell_mm over the part of the plate's
//                 footprint that the accepted points cover (NaN where no point fell), the
//                 paper's Figure 8
//   structure     the mean e (and its standard error, std / sqrt(n)) in kStructureBins equal
//                 bins of the image column u, the row v and the stand-off (the point's
//                 distance from {S}): a lens-model error shows as a curve beyond the error bars,
//                 a robot error as scatter between scans rather than a trend
//   per scan      each scan's accepted points: count, mean e, std, mean stand-off (a robot
//                 error shows as steps between scans)
#ifndef LPCAL_SOLVER_REPORT_DATA_H_
#define LPCAL_SOLVER_REPORT_DATA_H_

#include <vector>

#include "model/parameters.h"
#include "model/plate.h"
#include "model/scan_set.h"
#include "solver/reconstruct.h"

namespace lpcal {

struct DeviationStats {
  size_t points = 0;    // accepted
  size_t rejected = 0;  // beyond the gate
  double mean = 0.0, std = 0.0, skewness = 0.0, kurtosis = 0.0;
  double bin_low = 0.0, bin_width = 0.0;
  std::vector<size_t> counts;
};

struct DeviationMap {
  double x0 = 0.0, y0 = 0.0, cell_mm = 1.0;  // lower-left corner of cell (0, 0)
  int nx = 0, ny = 0;
  std::vector<double> mean;  // row-major, iy * nx + ix; NaN: no point
  double At(int ix, int iy) const { return mean[static_cast<size_t>(iy) * nx + ix]; }
};

// The mean deviation of the accepted points in equal bins of one quantity x.
constexpr int kStructureBins = 32;
struct BinnedDeviation {
  double x0 = 0.0, width = 1.0;  // bin b covers [x0 + b width, x0 + (b + 1) width)
  std::vector<size_t> count;
  std::vector<double> mean, std;  // NaN where count is 0 (std: where count < 2)
};

// The mean (and std) of e over the accepted points in kStructureBins equal bins of x over the
// accepted points' range of x (the largest in the last bin).
BinnedDeviation BinDeviation(const std::vector<double>& x, const std::vector<double>& e,
                             const std::vector<bool>& accepted);

struct ScanDeviation {
  size_t points = 0;  // accepted
  double mean = 0.0, std = 0.0;
  double range_mm = 0.0;  // the mean stand-off of those points
};

struct ReportData {
  std::vector<ReconstructedPoint> points;  // plate frame
  std::vector<double> deviation;           // e per point (mm)
  std::vector<bool> accepted;
  DeviationStats stats;
  DeviationMap map;
  BinnedDeviation by_u, by_v, by_range;  // the header's structure
  std::vector<ScanDeviation> per_scan;   // index: scan
  bool sensor_xz = false;                // u, v are the pairs' x, z (mm), not pixels
};

ReportData BuildReportData(const ScanSet& scans, const ParamVector& values,
                           const PlateGeometry& plate, double gate_mm, double cell_mm = 1.0,
                           int bins = 81);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_REPORT_DATA_H_
