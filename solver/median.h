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
  // The middle order statistics by selection (linear time; a full sort of a 4 M-point sample
  // took ~0.4 s): the n/2-th, and for an even count the largest of those below it.
  const size_t n = x.size();
  std::nth_element(x.begin(), x.begin() + n / 2, x.end());
  const double upper = x[n / 2];
  if (n % 2) return upper;
  return 0.5 * (*std::max_element(x.begin(), x.begin() + n / 2) + upper);
}

}  // namespace lpcal

#endif  // LPCAL_SOLVER_MEDIAN_H_
