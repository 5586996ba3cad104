// The median of a sample's finite values (the mean of the middle two for an even count; NaN
// when none is finite), for the benchmarks' and the Monte Carlo's summaries.
#ifndef LPCAL_SOLVER_MEDIAN_H_
#define LPCAL_SOLVER_MEDIAN_H_

#include <algorithm>
#include <cmath>
#include <vector>

namespace lpcal {

inline double Median(std::vector<double> x) {
  x.erase(std::remove_if(x.begin(), x.end(), [](double v) { return !std::isfinite(v); }), x.end());
  if (x.empty()) return std::nan("");
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

}  // namespace lpcal

#endif  // LPCAL_SOLVER_MEDIAN_H_
