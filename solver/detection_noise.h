// The detection noise sigma_v measured from the data alone, apart from the robot's error: the
// one sigma_v of a result (the robot covariance's detection part, solver/covariance.h, and
// the GUM budget's u_V, solver/gum_budget.h).
//
// On the plate's flat top (Ref = 0 and no groove within reach: Ref's gradient exactly 0) the
// residual of point i in pixels of v (sensor_xz scans: in mm of z) is
//   q_i = e_i / (de_i/dv),   e = Ref(X_R, Y_R) - Z_R at the solution.
// Along one profile q_i = g(a_i) + n_i, a_i the point's column (x for sensor_xz): g is smooth
// in a — a rigid error of the scan's pose, a flatness or lens-model misfit, seen on a plane
// through the smooth pixel-to-plate map — and n_i is the detection noise, independent per
// point. For three neighbouring flat-top points a_0 < a_1 < a_2 of one profile, h_1 = a_1 -
// a_0, h_2 = a_2 - a_1, the normalized second difference
//   d = (h_2 q_0 - (h_1 + h_2) q_1 + h_1 q_2) / sqrt(h_2^2 + (h_1 + h_2)^2 + h_1^2)
// is zero for any g linear in a (a plane's error, whatever the robot did) and has variance
// sigma_v^2 for independent noise of std sigma_v; so
//   sigma_v = 1.4826 median |d|      (robust to outliers, as RobustSigma),
// with uniform spacing d = (q_0 - 2 q_1 + q_2) / sqrt(6). A triplet with h_2 / h_1 outside
// [1/3, 3] (a gap: dropped or gated points between) is not used. What remains of g is its
// curvature over two column steps (~g'' h^2). What it cannot see: noise correlated between
// neighbouring columns (a speckle grain several pixels wide) is partly cancelled, so sigma_v
// is then low.
#ifndef LPCAL_SOLVER_DETECTION_NOISE_H_
#define LPCAL_SOLVER_DETECTION_NOISE_H_

#include <cstddef>
#include <vector>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/observations.h"

namespace lpcal {

struct DetectionNoise {
  double sigma_v = 0.0;  // px of v (sensor_xz: mm of z); NaN with no triplet
  size_t triplets = 0;   // second differences it was taken from
};

// One profile's flat-top points as (a_i, q_i), in any order: the second differences above
// appended to `d` (the points are sorted by a first).
void AppendSecondDifferences(std::vector<std::pair<double, double>> points, std::vector<double>* d);

// sigma_v over every `profile_stride`-th profile of obs (1: all of them) at `values`, the
// profiles shared among `threads` threads (0: all cores; the result does not depend on it: a
// median does not depend on the order).
DetectionNoise MeasureDetectionNoise(const Observations& obs, const ParamVector& values,
                                     const PlateGeometry& plate, int threads = 0,
                                     int profile_stride = 1);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_DETECTION_NOISE_H_
