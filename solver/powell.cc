#include "solver/powell.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace lpcal {

namespace {
constexpr double kGolden = 1.6180339887498949;         // growth of the bracketing steps
constexpr double kGoldenSection = 0.3819660112501051;  // 2 - golden ratio
}  // namespace

std::string PowellOptions::Check() const {
  std::ostringstream err;
  if (!(initial_step > 0.0)) err << "solver.powell.initial_step must be > 0; ";
  if (!(line_tolerance > 0.0)) err << "solver.powell.line_tolerance must be > 0; ";
  if (!(sweep_tolerance > 0.0)) err << "solver.powell.sweep_tolerance must be > 0; ";
  if (max_sweeps < 1) err << "solver.powell.max_sweeps must be >= 1; ";
  if (max_evaluations < 1) err << "solver.powell.max_evaluations must be >= 1; ";
  if (max_bracket_expansions < 1) err << "solver.powell.max_bracket_expansions must be >= 1; ";
  if (!(max_step >= initial_step)) err << "solver.powell.max_step must be >= initial_step; ";
  if (max_line_iterations < 1) err << "solver.powell.max_line_iterations must be >= 1; ";
  return err.str();
}

LineBracket BracketMinimum(const std::function<double(double)>& phi, double phi0, double step,
                           int max_expansions, double max_step) {
  CHECK_GT(max_step, 0.0);
  step = std::min(step, max_step);
  LineBracket br;
  double a = 0.0, fa = phi0;
  double b = step, fb = phi(b);
  if (!(fb < fa)) {
    const double fm = phi(-step);
    if (!(fm < fa)) {  // neither side is lower: [-h, h] holds the minimum
      br.a = -step, br.fa = fm, br.b = 0.0, br.fb = fa, br.c = step, br.fc = fb;
      return br;
    }
    b = -step, fb = fm;
  }
  // Downhill from a through b: grow the step until phi stops falling or |t| reaches max_step.
  auto next = [&](double from, double to) {
    const double t = to + kGolden * (to - from);
    return std::clamp(t, -max_step, max_step);
  };
  double c = next(a, b), fc = phi(c);
  for (int k = 0; fc < fb && c != b && k < max_expansions; ++k) {
    a = b, fa = fb;
    b = c, fb = fc;
    c = next(a, b);
    if (c == b) break;  // at the cap
    fc = phi(c);
  }
  br.a = a, br.fa = fa, br.b = b, br.fb = fb, br.c = c, br.fc = fc;
  br.found = !(fc < fb) && c != b;
  if (!br.found && fc < fb) br.b = c, br.fb = fc;  // still falling at the last step: c is best
  return br;
}

LineMinimum BrentMinimize(const std::function<double(double)>& phi, const LineBracket& bracket,
                          double tolerance, int max_iterations) {
  double lo = std::min(bracket.a, bracket.c), hi = std::max(bracket.a, bracket.c);
  // x: best point so far; w: second best; v: the previous w.
  double x = bracket.b, fx = bracket.fb;
  double w = x, fw = fx, v = x, fv = fx;
  double step = 0.0;       // the last step taken
  double step_prev = 0.0;  // the one before it
  LineMinimum out;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    const double mid = 0.5 * (lo + hi);
    // Done when [lo, hi] lies within x ± 2 tolerance.
    if (std::abs(x - mid) <= 2.0 * tolerance - 0.5 * (hi - lo)) break;
    bool golden = true;
    if (std::abs(step_prev) > tolerance) {
      // Vertex of the parabola through (x, fx), (w, fw), (v, fv), as x + p/q.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      // Accept it inside (lo, hi) and when shorter than half the step before last: a parabola
      // that does not shrink the steps fast enough is not converging.
      if (q != 0.0 && std::abs(p) < std::abs(0.5 * q * step_prev) && p > q * (lo - x) &&
          p < q * (hi - x)) {
        step_prev = step;
        step = p / q;
        const double u = x + step;
        if (u - lo < 2.0 * tolerance || hi - u < 2.0 * tolerance) {
          step = mid >= x ? tolerance : -tolerance;  // not too close to an end
        }
        golden = false;
      }
    }
    if (golden) {  // golden section of the larger part
      step_prev = (x >= mid) ? lo - x : hi - x;
      step = kGoldenSection * step_prev;
    }
    // Never evaluate closer than the tolerance to x: the difference would be noise.
    const double u =
        std::abs(step) >= tolerance ? x + step : x + (step >= 0.0 ? tolerance : -tolerance);
    const double fu = phi(u);
    if (fu <= fx) {  // u is the new best: the interval shrinks to x's side of it
      (u >= x ? lo : hi) = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {  // x stays best: the interval shrinks to u
      (u < x ? lo : hi) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  out.t = x;
  out.f = fx;
  return out;
}

PowellResult PowellMinimize(const PowellObjective& f, std::vector<double> x0,
                            const PowellOptions& options, const PowellHooks& hooks) {
  const std::string error = options.Check();
  CHECK(error.empty()) << error;
  const size_t n = x0.size();
  CHECK_GT(n, 0u);
  PowellResult result;
  long& evaluations = result.evaluations;
  auto eval = [&](const std::vector<double>& x) {
    ++evaluations;
    return f(x);
  };
  std::vector<std::vector<double>> dirs(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) dirs[i][i] = 1.0;

  std::vector<double> x = std::move(x0);
  std::vector<double> trial(n);
  // Minimizes along unit direction u from x (with f(x) = fx); moves x, returns the new f.
  auto line_minimize = [&](const std::vector<double>& u, double fx) {
    auto phi = [&](double t) {
      for (size_t i = 0; i < n; ++i) trial[i] = x[i] + t * u[i];
      return eval(trial);
    };
    const LineBracket br = BracketMinimum(phi, fx, options.initial_step,
                                          options.max_bracket_expansions, options.max_step);
    const LineMinimum m =
        br.found ? BrentMinimize(phi, br, options.line_tolerance, options.max_line_iterations)
                 : LineMinimum{br.b, br.fb, 0};
    if (m.f < fx) {  // only ever move downhill
      for (size_t i = 0; i < n; ++i) x[i] += m.t * u[i];
      return m.f;
    }
    return fx;
  };

  double fx = 0.0;
  bool stopped = false;
  for (result.sweeps = 0; result.sweeps < options.max_sweeps;) {
    if (evaluations >= options.max_evaluations) {
      result.message =
          "the evaluation limit (" + std::to_string(options.max_evaluations) + ") was reached";
      break;
    }
    if (hooks.begin_sweep) hooks.begin_sweep(x);
    const double f0 = fx = eval(x);
    const std::vector<double> x_start = x;
    double largest_decrease = 0.0;
    size_t largest_index = 0;
    for (size_t i = 0; i < n; ++i) {
      const double before = fx;
      fx = line_minimize(dirs[i], fx);
      if (before - fx > largest_decrease) {
        largest_decrease = before - fx;
        largest_index = i;
      }
    }
    ++result.sweeps;
    const bool small =
        2.0 * (f0 - fx) <= options.sweep_tolerance * (std::abs(f0) + std::abs(fx)) + 1e-300;
    if (!small) {
      // Powell's test for taking the sweep's displacement d into the set.
      std::vector<double> d(n), extrapolated(n);
      double norm = 0.0;
      for (size_t i = 0; i < n; ++i) {
        d[i] = x[i] - x_start[i];
        extrapolated[i] = x[i] + d[i];
        norm += d[i] * d[i];
      }
      norm = std::sqrt(norm);
      const double fe = eval(extrapolated);
      if (fe < f0 && norm > 0.0) {
        const double a = f0 - fx - largest_decrease;
        const double b = f0 - fe;
        if (2.0 * (f0 - 2.0 * fx + fe) * a * a < b * b * largest_decrease) {
          for (double& di : d) di /= norm;
          fx = line_minimize(d, fx);
          dirs[largest_index] = dirs[n - 1];  // the oldest direction moves up
          dirs[n - 1] = d;
        }
      }
    }
    if (hooks.end_sweep && !hooks.end_sweep({result.sweeps, fx, evaluations})) {
      result.message = "stopped by the caller";
      stopped = true;
      break;
    }
    if (small) {
      result.converged = true;
      result.message = "a sweep lowered f by less than the relative sweep tolerance";
      break;
    }
  }
  if (!result.converged && !stopped && result.message.empty()) {
    result.message = "the sweep limit (" + std::to_string(options.max_sweeps) + ") was reached";
  }
  result.x = std::move(x);
  result.f = fx;
  return result;
}

}  // namespace lpcal
