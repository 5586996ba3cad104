#include "solver/point_loss.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace lpcal {

namespace {

// median_i |e_i| / sqrt(sigma_v^2 s_i^2 + tau^2) over the points with a finite e and slope,
// and (`at`) the index in e of the point that holds it (ties: the lower index).
double MedianStandardized(const std::vector<double>& e, const std::vector<double>& slopes,
                          double sigma_v, double tau, std::vector<std::pair<double, size_t>>* work,
                          size_t* at = nullptr) {
  work->clear();
  for (size_t i = 0; i < e.size(); ++i) {
    if (!std::isfinite(e[i]) || !std::isfinite(slopes[i])) continue;
    const double a = sigma_v * slopes[i];
    const double sigma = std::sqrt(a * a + tau * tau);  // not std::hypot: see AtSlope
    if (sigma > 0.0) work->emplace_back(std::abs(e[i]) / sigma, i);
  }
  if (work->empty()) return 0.0;
  const size_t mid = work->size() / 2;
  std::nth_element(work->begin(), work->begin() + mid, work->end());
  if (at) *at = (*work)[mid].second;
  return (*work)[mid].first;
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
  std::vector<std::pair<double, size_t>> work;
  if (MedianStandardized(e, slopes, sigma_v, 0.0, &work) <= kGaussianMedianAbs) return 0.0;
  // sigma_i >= tau, so at tau = median |e| / 0.6745 the median is at most 0.6745.
  std::vector<double> magnitude;
  for (size_t i = 0; i < e.size(); ++i) {
    if (std::isfinite(e[i]) && std::isfinite(slopes[i])) magnitude.push_back(std::abs(e[i]));
  }
  const size_t mid = magnitude.size() / 2;
  std::nth_element(magnitude.begin(), magnitude.begin() + mid, magnitude.end());
  // A bracket by bisection (the median falls as tau grows), then the root itself: where the
  // median point m is the same at tau and at the tau that m alone gives,
  // |e_m|^2 / (sigma_v^2 s_m^2 + tau^2) = 0.6745^2, the median is 0.6745 exactly. The root
  // is then a continuous function of the residuals (the median point changes only where two
  // standardized values cross, and there they are equal), where the bisection's midpoint
  // jumped by up to its tolerance when a tiny change of the residuals flipped a step: the
  // final stage's floors then moved with its start (auto_start_test's two paths to one
  // minimum ended 1.3e-4 std apart with a 1 % bisection per profile, 6.5e-7 with the root).
  double lo = 0.0, hi = magnitude[mid] / kGaussianMedianAbs;
  for (int it = 0; it < 40 && hi - lo > 1e-2 * hi; ++it) {
    const double tau = 0.5 * (lo + hi);
    (MedianStandardized(e, slopes, sigma_v, tau, &work) > kGaussianMedianAbs ? lo : hi) = tau;
  }
  const double bracket = 0.5 * (lo + hi);
  size_t m = 0;
  MedianStandardized(e, slopes, sigma_v, bracket, &work, &m);
  for (int it = 0; it < 16; ++it) {
    const double a = sigma_v * slopes[m];
    const double t2 = e[m] * e[m] / (kGaussianMedianAbs * kGaussianMedianAbs) - a * a;
    const double tau = t2 > 0.0 ? std::sqrt(t2) : 0.0;
    size_t m_next = 0;
    MedianStandardized(e, slopes, sigma_v, tau, &work, &m_next);
    if (m_next == m) return tau;  // the root
    m = m_next;
  }
  return bracket;  // the median point did not settle (a cycle of crossings): the bracket's
}

std::vector<double> ProfileResidualFloors(const Observations& obs, const std::vector<double>& d,
                                          const std::vector<double>& slopes, double sigma_v,
                                          double fallback, int profile_stride, int threads) {
  CHECK_GE(profile_stride, 1);
  CHECK_EQ(d.size(), obs.NumPoints());
  CHECK_EQ(slopes.size(), obs.NumPoints());
  std::vector<double> floors(obs.profiles.size(), fallback);
  ParallelFor(obs.profiles.size(), threads, [&](size_t begin, size_t end) {
    std::vector<double> e, s;
    for (size_t j = begin; j < end; ++j) {
      if (j % static_cast<size_t>(profile_stride) != 0) continue;
      const ProfileObservation& po = obs.profiles[j];
      e.clear();
      s.clear();
      for (uint32_t i = po.begin; i < po.end; ++i) {
        if (!std::isfinite(d[i]) || !std::isfinite(slopes[i])) continue;
        e.push_back(d[i]);
        s.push_back(slopes[i]);
      }
      if (e.size() >= kMinProfileFloorPoints) floors[j] = ResidualFloor(e, s, sigma_v);
    }
  });
  return floors;
}

}  // namespace lpcal
