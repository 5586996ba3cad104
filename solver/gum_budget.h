// The GUM uncertainty budget of a measured point (the paper's section 5.4: eqs. 18-22,
// Tables A2 and 4), with lpcal's departures from it stated.
//
// A point P_R = (X_R, Y_R, Z_R) measured at pixel (u, v) from robot pose T_BF is
//   P_R = f(u, v, p, T_BF)    (model/transform_chain.h: PlatePointFromPixel)
// and its standard uncertainty per axis i combines three independent contributions:
//   transformation  u_tp,i^2 = c_i C c_i^T, c_i = dP_i/dp over the free parameters (the
//                   sensitivity coefficients, Table A2), C their covariance         (eq. 18)
//   robot           u_rob,i^2 = u_t^2 + u_r^2 (|l|^2 - l_i^2) + u_j^2,   l = the lever from the
//                   sensor's origin to the point in {R} (a rotation omega about that origin
//                   moves the point by omega x l, whose i-th component has variance
//                   u_r^2 (|l|^2 - l_i^2) for omega ~ u_r per axis; a translation by t)
//                   with uncertainty.robot_model "arm" (solver/covariance.h) also the arm's
//                   error at the pose: delta = t + omega x l, eta = (t, omega) = A [kappa; n]
//                   at the pose's joints, var = (R_BR^T [I | -[l]x] A A^T [I | -[l]x]^T R_BR)_ii
//                   (kappa, n per unit std). Counted as independent of the transformation
//                   term, though the cell's share of it is one error shared with the
//                   calibration, which takes part of it up: the budget does not credit that.
//   detection       u_det,i^2 = (dP_i/du u_U)^2 + (dP_i/dv u_V)^2
//   stated          u_st,i^2 = sum_q (dP_i/dq + c_i S_q)^2 u_q^2 over the fixed parameters q
//                   with a stated uncertainty u_q and the plate's tolerances (type B; S_q the
//                   fit's response to q, solver/covariance.h; a plate tolerance moves no
//                   measured point itself: dP_i/dq = 0): the point's total derivative. Its
//                   share of C is taken out of the transformation term (C - C_stated there)
//   per axis        u_c,i = sqrt(u_tp,i^2 + u_rob,i^2 + u_det,i^2 + u_st,i^2)   (eqs. 19-21)
//   Euclidean       u_c = sqrt(u_c,X^2 + u_c,Y^2 + u_c,Z^2), and so for each contribution
//                   (Table 4's rows: e.g. the robot's 0.173 mm = sqrt(3) x 0.1 mm)    (eq. 22)
// All derivatives by autodiff (one Jet over the 26 parameters and u, v).
//
// Departures from the paper, each because the paper's form is a special case of it:
//  - Detection on every axis: eqs. 19-21 put u_U on Y_R only and u_V on Z_R only (the
//    sensor roughly aligned with {R}); here each axis gets both through its own dP_i/du and
//    dP_i/dv, so a tilted sensor is counted right. The sensitivities are to the pixel (u, v)
//    itself, where the paper writes dY_R/dc_U and dZ_R/dc_V (the same up to sign for a shift).
//  - The robot's rotation and jitter: the paper's u_robot is a translation per axis (u_t);
//    u_r (the rotation's lever) and u_j (a per-profile jitter) are lpcal's, 0 gives the paper's.
//  - The stated line: the paper counts its fixed parameters (cU, cV, theta, ...) as exact.
//  - u_V from detection alone: the paper took it from the data; here it is the result's one
//    sigma_v (solver/covariance.h): measured from the second differences of the flat-top
//    residuals (solver/detection_noise.h), which the robot's per-scan rigid error does not
//    reach. The residuals' own spread on the flat top would count the robot twice (measured:
//    0.178 px on a paper-robot simulation with 0.1 px detection noise), once here and once
//    in u_rob. Or set (uncertainty.u_v_px >= 0).
//
// The reference point: the image centre ((W-1)/2, (H-1)/2) seen from the middle profile of
// scan `scan`, by default (-1) of the scan whose image centre lies nearest the plate's top
// (|Z_R| least: the mid-range stand-off).
#ifndef LPCAL_SOLVER_GUM_BUDGET_H_
#define LPCAL_SOLVER_GUM_BUDGET_H_

#include <array>
#include <cmath>
#include <string>

#include "model/parameters.h"
#include "model/scan_set.h"
#include "solver/calibration_options.h"
#include "solver/covariance.h"
#include "solver/observations.h"

namespace lpcal {

struct GumBudget {
  bool computed = false;
  double u_px = 0.0, v_px = 0.0;     // the reference pixel
  int scan = 0, profile = 0;         // and pose
  std::array<double, 3> point_mm{};  // P_R there
  // Sensitivities: d(X_R, Y_R, Z_R)/d(parameter) per parameter (units: mm per the parameter's
  // unit), and to u and v (mm/px).
  std::array<std::array<double, kNumParams>, 3> c_param{};
  std::array<double, 3> c_u{}, c_v{};
  double u_u_px = 0.0, u_v_px = 0.0;
  bool u_v_from_data = false;
  size_t u_v_points = 0;  // points u_V was taken from
  double u_robot_mm = 0.0, u_robot_deg = 0.0, u_jitter_mm = 0.0;
  bool robot_arm = false;  // the robot line holds the arm model's error at the pose (above)
  CovarianceType covariance_estimate = CovarianceType::kRobot;  // which covariance u_tp used
  // Per axis X, Y, Z and, last, the Euclidean combination.
  std::array<double, 4> detection{}, robot{}, transformation{}, stated{}, combined{};
};

// `values`, `covariance` at the solution. Robot and jitter from options.uncertainty.
// `scan`, `u_px`, `v_px`: another reference than the header's (NaN: the image centre).
GumBudget ComputeGumBudget(const ScanSet& scans, const Observations& obs, const ParamVector& values,
                           const CovarianceEstimate& covariance, const CalibrationOptions& options,
                           int scan = -1, double u_px = std::nan(""), double v_px = std::nan(""));

}  // namespace lpcal

#endif  // LPCAL_SOLVER_GUM_BUDGET_H_
