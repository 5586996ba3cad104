// The gauge held inside the solve: parameters that the data cannot determine, found from the
// Jacobian after the coarse stages and held at their start values for the rest of the solve.
//
// With every parameter free the model has exactly null directions (docs/model.md, "The gauge:
// what the data cannot determine"): theta with the hand-eye rotation (theta turns {S} about Z_S,
// which RX_SZ..RZ_SZ reproduce), and f with dU and dV (they enter as dU/f and dV/f). Along such a
// direction every value fits equally, and Levenberg-Marquardt, whose damped steps have no
// preference along it, crawls without converging. Nearly null directions do the same in
// practice: on the paper's cell with every parameter free (40 profiles a scan) two directions
// of cV, alpha, L, dV and Z_SZ lie at 1.4e-6 and 2.8e-6 of the largest singular value at the
// solution (cV's std along them: 500 px, the height of the image), and LM moved along them
// for 3 x 100 iterations (120 s) without converging; with theta, dU, cV and dV held the same
// fit converged in 18 iterations (3.7 s, against 3.4 s for the default configuration) at the
// same DEV (docs/model.md, "The gauge").
//
// The search. R (R^T R = J^T J, solver/covariance.h's square-root information) at the current
// values; over the free columns, J_n = R_f N with unit columns (N = diag(1 / |R_a|), as
// identifiability.h scales them), SVD J_n = U diag(s) V^T. While the smallest s_p is below
// gauge_threshold * s_1: its direction v_p's parameters (|v_p,a| >= kDirectionComponent) give
// the one to hold by identifiability.h's rule (RecommendFix: theta, cU, cV, dU, dV, ... first),
// that column leaves the free set, and the SVD is taken again. One at a time, because two
// exactly null directions share one singular value (~1e-16) and their vectors are any basis of
// the plane they span: each may mix both, and holding one parameter removes one direction.
//
// The covariance (solver/calibrate.cc) searches again at the solution, on the final stage's R,
// with svd_threshold for both thresholds and the held parameters preferred: a held parameter
// whose direction is exactly null there too (theta's, f's with dU and dV: the algebra's) is
// `null`, left out of the covariance, and has no std; the others stay in it and are reported
// with their (large) std. A direction can be exactly null at the start and not at the
// solution: with the distortion at its start (k1 = k2 = p1 = p2 = 0) cV trades exactly with
// Z_SZ, and alpha with dV and L; the solution's distortion separates them to 1e-6.
#ifndef LPCAL_SOLVER_GAUGE_H_
#define LPCAL_SOLVER_GAUGE_H_

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "model/parameters.h"

namespace lpcal {

struct GaugeHold {
  int param = -1;         // held at its start value
  double value = 0.0;     // that value
  double relative = 0.0;  // s_p / s_1 of the direction it was held for, where found
  bool null = false;      // exactly unobservable (the header: at the solution, once searched)
  std::vector<std::pair<int, double>> components;  // the direction, largest first
};

// The holds, in the order found (the header's search), for R over all kNumParams columns and
// the free set `free`; empty if no direction lies below gauge_threshold (0: no search).
// `prefer`: parameters held first when a direction has them (in that order), before
// RecommendFix's rule.
std::vector<GaugeHold> FindGauge(const Eigen::MatrixXd& R, const ParamFlags& free,
                                 double svd_threshold, double gauge_threshold,
                                 const std::vector<int>& prefer = {});

// One hold in words: what was held, at which value, along which direction, and why.
std::string DescribeGaugeHold(const GaugeHold& hold, double gauge_threshold);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_GAUGE_H_
