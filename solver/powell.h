// Powell's direction-set method (M.J.D. Powell, Comput. J. 7, 1964): the minimum of f: R^n -> R
// from function values alone, as the paper's section 4.3 uses it. Written from the method's
// description.
//
// Sweep. From x_0, minimize f along each direction u_1 … u_n of the set in turn (a line
// minimization each), ending at x_n with f_n. Let Δ be the largest decrease that one of those
// line minimizations gave, u_m its direction, and d = x_n - x_0 the sweep's net displacement.
// Powell's test: with f_e = f(x_0 + 2 d) (the point one more displacement on), the set is kept
// as it is when
//   f_e >= f_0   or   2 (f_0 - 2 f_n + f_e) (f_0 - f_n - Δ)^2 >= (f_0 - f_e)^2 Δ,
// i.e. when d is no new downhill direction or adding it would make the set nearly dependent.
// Otherwise f is minimized along d as well and d (scaled to unit length) replaces u_m.
// The search ends when a sweep lowers f by a relative amount below `sweep_tolerance`:
//   2 (f_0 - f_n) <= sweep_tolerance (|f_0| + |f_n|) + 1e-300.
//
// Line minimization of φ(t) = f(x + t u), |u| = 1:
//  1. Bracket: with h = initial_step, φ(h) < φ(0) sets the downhill sense (else φ(-h) is tried;
//     when neither is lower, [-h, h] holds the minimum). Steps then grow by the golden ratio
//     1.618 downhill while φ falls: a < b < c (or a > b > c) with φ(b) <= φ(a), φ(c). No
//     point beyond |t| = max_step is tried: where φ still falls there, the line minimization
//     ends at the cap (the next sweep goes on from it).
//  2. Brent's method on [a, c]: a parabola through the three best points proposes the next
//     point when it lies inside the interval and the step is less than half the one before last;
//     otherwise a golden-section step (0.382 of the larger part) is taken. Ends when the
//     interval around the best point is within ±line_tolerance (absolute, in the units of x).
//
// The caller scales x so that unit steps change f comparably in every coordinate (the paper's
// eq. 15): the initial bracket step and the tolerances are then meaningful for all of them.
#ifndef LPCAL_SOLVER_POWELL_H_
#define LPCAL_SOLVER_POWELL_H_

#include <functional>
#include <string>
#include <vector>

namespace lpcal {

struct PowellOptions {
  double initial_step = 1.0;      // first bracket step, in the units of x
  double line_tolerance = 1e-3;   // absolute, in the units of x
  double sweep_tolerance = 2e-4;  // relative decrease of f per sweep (the paper's 0.02 %)
  int max_sweeps = 200;
  long max_evaluations = 10000000;
  int max_bracket_expansions = 60;  // 1.618^60 ≈ 3.5e12 initial steps
  double max_step = 1e300;          // |t| of a bracket point never exceeds it
  int max_line_iterations = 100;    // Brent iterations per line minimization
  std::string Check() const;        // empty if usable
};

struct PowellSweepRecord {
  int sweep = 0;  // 1-based
  double f = 0.0;
  long evaluations = 0;  // so far
};

struct PowellResult {
  std::vector<double> x;
  double f = 0.0;
  int sweeps = 0;
  long evaluations = 0;
  bool converged = false;  // the sweep tolerance was met
  std::string message;
};

struct PowellHooks {
  // Before every sweep, at the current point; the objective may change here (the calibration
  // resets its outlier gate), f is evaluated afresh after it.
  std::function<void(const std::vector<double>& x)> begin_sweep;
  // After every sweep; returning false stops the search (reported as not converged).
  std::function<bool(const PowellSweepRecord&)> end_sweep;
};

using PowellObjective = std::function<double(const std::vector<double>& x)>;

// Minimizes f from x0 with the coordinate directions as the initial set. options must pass
// Check() (CHECKed). f should return a large finite value where it is undefined.
PowellResult PowellMinimize(const PowellObjective& f, std::vector<double> x0,
                            const PowellOptions& options, const PowellHooks& hooks = {});

// The two parts of a line minimization, exposed for tests. phi is evaluated at t; phi0 = phi(0).
struct LineBracket {
  double a, b, c;     // a < b < c or a > b > c; phi(b) <= phi(a), phi(c)
  double fa, fb, fc;  // phi at each
  bool found = true;  // false: phi kept falling over max_bracket_expansions steps (b is best)
};
LineBracket BracketMinimum(const std::function<double(double)>& phi, double phi0, double step,
                           int max_expansions, double max_step = 1e300);

struct LineMinimum {
  double t = 0.0, f = 0.0;
  int iterations = 0;
};
LineMinimum BrentMinimize(const std::function<double(double)>& phi, const LineBracket& bracket,
                          double tolerance, int max_iterations);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_POWELL_H_
