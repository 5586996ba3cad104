#include "solver/point_loss.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lpcal {

namespace {

// median_i |e_i| / sqrt(sigma_v^2 s_i^2 + tau^2) over the points with a finite e and slope.
double MedianStandardized(const std::vector<double>& e, const std::vector<double>& slopes,
                          double sigma_v, double tau, std::vector<double>* work) {
  work->clear();
  for (size_t i = 0; i < e.size(); ++i) {
    if (!std::isfinite(e[i]) || !std::isfinite(slopes[i])) continue;
    const double sigma = std::hypot(sigma_v * slopes[i], tau);
    if (sigma > 0.0) work->push_back(std::abs(e[i]) / sigma);
  }
  if (work->empty()) return 0.0;
  const size_t mid = work->size() / 2;
  std::nth_element(work->begin(), work->begin() + mid, work->end());
  return (*work)[mid];
}

}  // namespace

double ResidualFloor(const std::vector<double>& all_e, const std::vector<double>& all_slopes,
                     double sigma_v) {
  constexpr double kGaussianMedianAbs = 0.6744897501960817;  // median |z|, z ~ N(0, 1)
  // Every k-th point, at most kMaxPoints of them: a median of 1e5 points is good to ~0.4 %
  // (1.25 / sqrt(n)), far finer than the factor 3 the loss puts on tau; at full density
  // (4.2 M points) the bisection over all of them took ~3 s.
  constexpr size_t kMaxPoints = kResidualFloorPoints;
  const size_t stride = std::max<size_t>(1, (all_e.size() + kMaxPoints - 1) / kMaxPoints);
  std::vector<double> e, slopes;
  for (size_t i = 0; i < all_e.size(); i += stride) {
    e.push_back(all_e[i]);
    slopes.push_back(all_slopes[i]);
  }
  std::vector<double> work;
  if (MedianStandardized(e, slopes, sigma_v, 0.0, &work) <= kGaussianMedianAbs) return 0.0;
  // sigma_i >= tau, so at tau = median |e| / 0.6745 the median is at most 0.6745.
  std::vector<double> magnitude;
  for (size_t i = 0; i < e.size(); ++i) {
    if (std::isfinite(e[i]) && std::isfinite(slopes[i])) magnitude.push_back(std::abs(e[i]));
  }
  const size_t mid = magnitude.size() / 2;
  std::nth_element(magnitude.begin(), magnitude.begin() + mid, magnitude.end());
  double lo = 0.0, hi = magnitude[mid] / kGaussianMedianAbs;
  for (int it = 0; it < 40 && hi - lo > 1e-4 * hi; ++it) {  // 1e-4: below the median's 0.4 %
    const double tau = 0.5 * (lo + hi);
    (MedianStandardized(e, slopes, sigma_v, tau, &work) > kGaussianMedianAbs ? lo : hi) = tau;
  }
  return 0.5 * (lo + hi);
}

}  // namespace lpcal
