// Starting values from the data: the hand-eye pose and/or the plate's pose, for a
// configuration that gives "value": "auto" (../FORMATS.md, "More in a configuration"), with
// the intrinsics at their stated (nominal) values. docs/model.md, "Automatic starts".
//
// 1. The top face. Every point of the plate lies on or below its top plane  n . P_B = d, with
//      P_B,k = R_i (Q P_S,k + t) + t_i          (R_i, t_i: base_from_flange of k's profile;
//                                              Q, t: flange_from_sensor, the unknowns)
//    so the plane is the points' upper envelope. Its loss of a signed distance r = n.P_B - d:
//      rho(r) = a^2 log(1 + (r/a)^2)                 r > 0  (above: a = kAboveScaleMm)
//      rho(r) = w c^2 log(1 + (r/c)^2)               r < 0  (below: w = kBelowWeight,
//                                                            c = kPlaneScaleMm)
//    F = (1/N) sum_k rho(r_k). Points above the plane cost fully, groove points (4-6.5 mm
//    below) a hundredth, gross outliers (tens of mm either side) little. A symmetric flatness
//    fit is not enough: it prefers geometries that flatten the grooves (measured on the paper
//    simulation: the laser sheet tilted 20 deg, RY_SZ -35 deg against the truth's -15).
//    For each hand-eye rotation Q of a grid (Z_S along Fibonacci directions, rolls about it,
//    about 20 deg apart: 1,800 rotations), the plane and t follow by iteratively reweighted
//    Gauss-Newton with Q held, on a subset of 1,500 points. The derivatives, with n moved in
//    its tangent plane (b1, b2) and Q <- Q exp([w]x):
//      dr/dt = R_i^T n,   dr/dd = -1,   dr/d(b) = b . P_B,   dr/dw = P_S x (Q^T R_i^T n).
//    A rotation that leaves the laser sheet within 30 deg of the plane is ruled out: then
//    every profile of a scan, the line turned along the motion, lies in one plane, which fits
//    any data (a triangulation sensor's sheet cuts the surface it measures steeply). The six
//    best rotations at least 30 deg apart are refined with Q free, then through the
//    calibration's own chain (model/transform_chain.h: the residual is Z_R, scaled as above)
//    with the free intrinsics too, since nominal intrinsics bend the top face (Table A1's
//    k1 = 0 against the simulated 0.065: with the intrinsics held, the refined rotation ended
//    20 deg off). The lowest cost wins. Only the robot's changes of orientation between scans
//    tell Q from the plane's tilt; the component of t along the viewing direction is told
//    from the plate's height only by them too (the Z_SZ / Z_BR correlation).
// 2. The plate in its plane (X_R, Y_R and the yaw), with the refined intrinsics. With h_k the
//    height above the plane, the points more than kDeepMm below the top face (h's 90th
//    percentile) lie in grooves. The yaw psi is where the groove period D shows along both
//    plate axes:
//      P(psi) = |sum_k exp(i 2 pi x_k(psi) / D)|^2 + |sum_k exp(i 2 pi y_k(psi) / D)|^2,
//    x_k, y_k the deep points' coordinates along the in-plane directions psi and psi + 90 deg,
//    over psi in [0, 90) in kYawStepDeg steps, refined by a parabola through the peak; the
//    phase of each sum puts the grooves' axes (mod D). That leaves the four quarter turns and
//    the whole-pitch shifts of the plate's centre within the points' extent: each is scored on
//    the exact plate by the truncated square of solver/pitch_shift.h (cap kCapMm, a point off
//    the footprint counts the cap), with the plate's height at the median of the points' own.
//    The plate's twins (a half turn always, a quarter turn where no point meets an edge) score
//    the same to rounding: of those within 1e-9, the one whose X_R points most along the
//    base's +X_B is kept (the documented rule, for want of a given plate start).
// The calibration then starts there, from the intrinsics as given; its pitch-shift search and
// retries (solver/pitch_shift.h, solver/lm_calibration.h) take over.
#ifndef LPCAL_SOLVER_AUTO_START_H_
#define LPCAL_SOLVER_AUTO_START_H_

#include <string>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/observations.h"

namespace lpcal {

constexpr double kPlaneScaleMm = 3.0;  // c: the regular grooves' depth is 4 mm
constexpr double kAboveScaleMm = 1.0;  // a: a point a few mm above the top is an outlier
constexpr double kBelowWeight = 0.01;  // w: groove points pull the plane down a little
constexpr double kDeepMm = 2.0;        // a groove point: half the regular depth below the top
constexpr double kYawStepDeg = 0.25;   // the period's peak is ~D / extent = 4.5 deg wide
constexpr double kCapMm = 2.0;         // the in-plane score's cap: twice the gate's, for a start

struct AutoStartResult {
  bool hand_eye = false;  // the hand-eye pose was found (else it was given)
  bool plate = false;     // the plate's pose was found (else it was given)
  ParamVector values{};   // the options' values with the found poses in place
  std::string failure;    // empty on success, else why no start could be found

  size_t points = 0;                   // the subset used
  int rotations_scored = 0;            // the grid over Q
  int rotations_refined = 0;           // the best that were refined with Q free
  double plane_score = 0.0;            // the top-face cost per point (mm^2) of the kept one
  double plane_score_second = 0.0;     // that of the best refined one > 20 deg from it (0: none)
  double period_contrast = 0.0;        // P(psi) / (2 N_deep^2): 1 for every deep point on an axis
  int plate_candidates = 0;            // quarter turns x pitch shifts scored
  double in_plane_score = 0.0;         // the kept candidate's S / (N cap^2)
  double in_plane_score_second = 0.0;  // the best that is not one of its twins
  int plate_twins = 1;                 // candidates within 1e-9 of the best (the kept one counts)
  double seconds = 0.0;

  std::string Describe() const;  // for calibrate's printout and the result's record
};

// Finds the hand-eye pose (if `hand_eye`) and the plate's pose (if `plate`) from the data;
// the other pose, the intrinsics and the plate geometry are taken from `values`.
// `free`: which intrinsics the top-face fit may refine on the way (it returns them as given).
AutoStartResult FindAutoStart(const Observations& obs, const ParamVector& values,
                              const ParamFlags& free, const PlateGeometry& plate_geometry,
                              bool hand_eye, bool plate, int threads);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_AUTO_START_H_
