// What the calibration report shows about the deviations (tools' `report`, io/report_html.h):
// every detected point through the calibration into the plate frame {R}, its deviation from
// the exact plate e = Ref(X_R, Y_R) - Z_R, and from the points the outlier gate accepts:
//   moments       mean, std, skewness  g1 = m3 / m2^1.5, kurtosis  b2 = m4 / m2^2 (3 for a
//                 Gaussian: the paper's check that what is left is noise)
//   histogram     `bins` equal bins over +-4 std about the mean (points beyond in the end bins)
//   deviation map the mean e in cells of cell_mm x cell_mm over the part of the plate's
//                 footprint that the accepted points cover (NaN where no point fell), the
//                 paper's Figure 8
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

struct ReportData {
  std::vector<ReconstructedPoint> points;  // plate frame
  std::vector<double> deviation;           // e per point (mm)
  std::vector<bool> accepted;
  DeviationStats stats;
  DeviationMap map;
};

ReportData BuildReportData(const ScanSet& scans, const ParamVector& values,
                           const PlateGeometry& plate, double gate_mm, double cell_mm = 1.0,
                           int bins = 81);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_REPORT_DATA_H_
