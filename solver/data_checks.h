// Checks of scans against what a calibration needs, made before any solve.
//
// Errors (the data cannot calibrate; the tool reports them as input errors, exit 2):
//   - fewer than two scans: the hand-eye needs scans from several robot orientations;
//   - a principal point (cU, cV) outside the image (image_v scans);
//   - a parameter free that the scans' kind does not have (AdaptToPointForm).
// Each check sees the options as AdaptToScans adapts them to the scans.
// AdaptToPointForm: image_v scans have no scale corrections sx, sz; sensor_xz scans no
// camera (f .. dV: the factory calibration stands in for it). Such a parameter is held fixed
// (and ignored: it does not enter the model) when its optimize flag is a default; stated
// free in the configuration, it is an error naming it.
// Measures that Calibrate() turns into a refusal with a not-converged result (exit 1):
//   - OrientationSpreadDeg: the largest rotation between any profile's flange orientation
//     and the first profile's, angle(R_0^T R_k). Below kMinOrientationSpreadDeg every scan
//     shares one orientation: with rotations R_k = R_0, point_in_plate =
//     plate_from_base (R_0 (R_SZ p + t_SZ) + t_k), in which R_0 t_SZ and the plate's
//     translation enter only as their sum, so the hand-eye translation is unobservable (and
//     the hand-eye rotation only as one product with the plate's).
//   - PointSpacingAlongLineMm: the median distance between neighbouring points of a profile
//     (in {S}, at the initial intrinsics). The coarse stage finds the plate's place from its
//     central grooves; points along the line farther apart than their half-width w_c (10.97 mm on
//     the paper's plate) leave at most one point across the groove each profile crosses, and with
//     the poses free the fit is refused: at 128x64 on the paper simulation (points 13-15 mm apart)
//     LM ended in one wrong minimum from all 8 starts, at 64x32 (6.8 mm) it converged from all 8
//     (docs/benchmarks.md, Figure 10; the spacings from test/calibrate_test.cc). Profiles
//     may lie farther apart than w_c: 8 profiles per scan (17 mm apart) converge from Table A1
//     (test/cli_test.sh), the 15 scans crossing the central groove at different places.
//   - PlateCoverage: the fraction of points that land within the plate's footprint
//     (|x_R| <= length/2, |y_R| <= width/2) at given parameters; zero at the initial values
//     means the initial plate or hand-eye pose is far off (or the poses are in another
//     convention), and the fit has nothing to pull on.
#ifndef LPCAL_SOLVER_DATA_CHECKS_H_
#define LPCAL_SOLVER_DATA_CHECKS_H_

#include <optional>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/plate.h"
#include "model/scan_set.h"
#include "solver/calibration_options.h"
#include "solver/observations.h"

namespace lpcal {

constexpr double kMinOrientationSpreadDeg = 1.0;

struct DataProblem {
  std::string place;  // e.g. "scans", "parameters.cU"
  std::string what;
};

// The errors listed above (empty: none).
std::vector<DataProblem> CalibrationDataErrors(const ScanSet& scans,
                                               const CalibrationOptions& options);

// The parameters that do not apply to `form`'s scans, held fixed where `options` left them
// at their default; the first one stated free, if any, as a problem (nothing changed then).
std::optional<DataProblem> AdaptToPointForm(PointForm form, CalibrationOptions* options);
// AdaptToPointForm, then for image_v scans the principal point a configuration left out
// (value_left_out) put at the image centre of the pixel-centre convention: cU = (W-1)/2,
// cV = (H-1)/2 (cV only when the file gives the height); both then no longer count as left out.
std::optional<DataProblem> AdaptToScans(const ScanSet& scans, CalibrationOptions* options);
// Whether parameter i enters the model of `form`'s scans.
bool AppliesToPointForm(int param, PointForm form);

double OrientationSpreadDeg(const ScanSet& scans);

struct Coverage {
  size_t on_plate = 0, total = 0;
  double Fraction() const { return total ? static_cast<double>(on_plate) / total : 0.0; }
};
Coverage PlateCoverage(const Observations& obs, const ParamVector& params,
                       const PlateGeometry& plate, int threads);

double PointSpacingAlongLineMm(const Observations& obs, const ParamVector& params);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_DATA_CHECKS_H_
