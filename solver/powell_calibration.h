// The paper's optimizer (section 4.3), the baseline that lpcal's Levenberg-Marquardt is
// measured against (docs/benchmarks.md). Calibrate() runs it for method "powell"
// (solver/method.h: the signature it shares with Levenberg-Marquardt).
//
// Merit. With C the parameter vector and g a gate threshold,
//   DEV_g(C) = sqrt( Σ_{|e_i| < g} e_i^2 / #{|e_i| < g} ),  e_i = Ref(X_R,i, Y_R,i) - Z_R,i,
// Ref the EXACT plate (eqs. 12-14), the gate of eq. 17: g = min(maxDZ, maxDZF · DEV^opt), with
// maxDZ = solver.powell.max_dz_mm (10 mm: the paper's far starts need a wide gate) and maxDZF
// the gate's. The reported DEV keeps the configuration's gate (1 mm), as for LM.
// DEV^opt, the current best DEV, is taken afresh at the start of every sweep of the search
// (the gated DEV, iterated to its fixed point, at the search's current point, which is its best
// point), and held during the sweep so that every line minimization sees one function. With
// no accepted point the merit is g; outside the model's domain (f <= 0, L <= 0, α outside
// (0°, 90°)) it is 1e10.
//
// Variables. Only the parameters marked optimize, each divided by its weight (eq. 15):
//   P_j = C_j / Weight_j,
// so that a unit step changes DEV comparably for each (Table A1: 1 mm, 0.1°, 0.1 mm for f, …).
//
// Coarse start (lpcal's, not the paper's; solver.powell.coarse_blur_mm, 0 turns it off): before
// the paper's search, Powell over the free pose parameters alone on the box-blurred plate
// (half-width 12.5 mm: only the central grooves remain), minimizing sqrt(mean Huber rho(e^2))
// over every point, Huber scale 3 robust sigma at its start: the objective of LM's coarse
// stage. The paper's gated merit on the exact plate, from hand-eye starts 8-10 deg off,
// led Powell into minima with RY_SZ 22-37 deg off or the plate a pitch over in 3 of 8 starts
// (measured at 16x8, docs/benchmarks.md); LM gets this start from its coarse stage too, so
// the two methods are compared on the same footing.
//
// The gauge (lpcal's, as for LM: solver/gauge.h): after the coarse start, R of the height
// residuals' Jacobian on the smooth surface of LM's first blend width, the one LM searches it
// on (SquareRootInformation over every profile);
// the parameters of its (nearly) null directions below solver.gauge_threshold are held at
// their values for the paper's search and its restarts (a restart interval along a null
// direction is a walk the merit cannot see, and the search's line minimizations along it end
// anywhere), recorded in the outcome's gauge and named in the warnings (solver/calibrate.cc).
//
// Restarts (eq. 16). After the first local minimum C^opt, each further local minimization
// starts from C^new_i = C^opt_i + U(-RI_i, RI_i) (only free parameters with RI_i > 0; the random
// numbers from a seeded 64-bit Mersenne twister, mapped to [0, 1) by their top 53 bits, so the
// same on every platform). Its result becomes C^opt only when it lowers DEV.
//
// Stop rule. After a restart, the relative change of the best DEV is below dev_tolerance
// (0.02 %: a restart that finds the same minimum or a worse one changes it by nothing) and the
// best DEV is at most DEV_max. Otherwise the restarts go on to max_iterations local
// minimizations in all; the result is then not converged and carries the service warning.
// Without any RI > 0 among the free parameters there is nothing to restart: the first local
// minimum decides.
//
// A failed search's next try (lpcal's, as for LM: solver/start_attempts.h): when the search
// fails badly (the stop rule not met, more than 5 % gated out or DEV above twice DEV_max) it
// runs once more from the automatic start (solver/auto_start.h) and the better by the
// truncated score is kept. Why: the restarts of eq. 16 move only the parameters with RI > 0
// (Table A1: none of the plate's), so a search that has carried the plate a pitch over can
// never bring it back. Measured on a second simulation of the paper's cell (seed 2, full
// density, 16x8; docs/benchmarks.md "Powell on a second simulation"): from a hand-eye start
// 4.8 deg / 5.6 deg off and a plate start 12 mm / 3 deg off, the coarse start followed a
// valley to RY_SZ 20 deg off, the exact-plate search then put the plate three pitches over
// (DEV 0.553 mm after 100 local minimizations) and the paper's search alone, without the
// coarse start, ended at DEV 1.46 mm; from the automatic start the search converged.
#ifndef LPCAL_SOLVER_POWELL_CALIBRATION_H_
#define LPCAL_SOLVER_POWELL_CALIBRATION_H_

#include "solver/calibration_options.h"
#include "solver/method.h"
#include "solver/observations.h"

namespace lpcal {

// Runs the search over obs from options.values: one StageRecord per local minimization (the
// coarse start first, if any), one IterationRecord per sweep; converged: the stop rule met.
// context.cancel true stops it after the sweep under way.
MethodOutcome RunPowell(const Observations& obs, const CalibrationOptions& options,
                        const MethodContext& context);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POWELL_CALIBRATION_H_
