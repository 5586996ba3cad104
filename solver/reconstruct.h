// Applying a calibration: every detected point of a scan set through the chain into the
// robot base frame {B} or the plate frame {R} (model/transform_chain.h).
#ifndef LPCAL_SOLVER_RECONSTRUCT_H_
#define LPCAL_SOLVER_RECONSTRUCT_H_

#include <array>
#include <vector>

#include "model/parameters.h"
#include "model/scan_set.h"

namespace lpcal {

enum class Frame { kBase, kPlate };

struct ReconstructedPoint {
  std::array<double, 3> p;
  int scan;
  // The detection it came from: column u and row v (px), or for sensor_xz scans the pair's
  // x and z (mm); and its distance from the sensor's origin {S} (mm), the stand-off.
  double u = 0.0, v = 0.0;
  double range_mm = 0.0;
};

std::vector<ReconstructedPoint> Reconstruct(const ScanSet& scans, const ParamVector& params,
                                            Frame frame);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_RECONSTRUCT_H_
