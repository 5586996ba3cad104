#include "solver/point_loss.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace lpcal {

double ResidualFloor(const std::vector<double>& all_e, const std::vector<double>& all_slopes,
                     double sigma_v) {
  constexpr double kGaussianMedianAbs = 0.6744897501960817;  // median |z|, z ~ N(0, 1)
  // Every k-th point, at most kMaxPoints of them: a median of 1e5 points is good to ~0.4 %
  // (1.25 / sqrt(n)), far finer than the factor 3 the loss puts on tau.
  constexpr size_t kMaxPoints = kResidualFloorPoints;
  const size_t stride = std::max<size_t>(1, (all_e.size() + kMaxPoints - 1) / kMaxPoints);
  // Point i's own root: |e_i| / sqrt(a_i^2 + tau^2) = 0.6745 at tau_i^2 = e_i^2 / 0.6745^2 -
  // a_i^2 (a_i = sigma_v s_i; 0 when its residual lies below 0.6745 a_i: it stays below for
  // every tau). Its standardized value exceeds 0.6745 exactly when tau < tau_i, so the median
  // of the standardized values is 0.6745 at the median of the tau_i: the root in one pass,
  // a continuous function of the residuals. (A bisection to a tolerance jumps by up to it
  // when a tiny change of the residuals flips a step: the final stage's floors then moved
  // with its start, and auto_start_test's two paths to one minimum ended 1.3e-4 std apart
  // with a 1 % bisection per profile, 6.5e-7 with the root.)
  std::vector<double> tau2;
  tau2.reserve(all_e.size() / stride + 1);
  for (size_t i = 0; i < all_e.size(); i += stride) {
    if (!std::isfinite(all_e[i]) || !std::isfinite(all_slopes[i])) continue;
    const double a = sigma_v * all_slopes[i];
    const double t2 = all_e[i] * all_e[i] / (kGaussianMedianAbs * kGaussianMedianAbs) - a * a;
    tau2.push_back(t2 > 0.0 ? t2 : 0.0);
  }
  if (tau2.empty()) return 0.0;
  const size_t mid = tau2.size() / 2;
  std::nth_element(tau2.begin(), tau2.begin() + mid, tau2.end());
  return std::sqrt(tau2[mid]);
}

std::vector<double> ProfileResidualFloors(const Observations& obs,
                                          const std::vector<double>& slopes,
                                          const std::vector<double>& roots, double sigma_v,
                                          double fallback, int profile_stride, int threads) {
  CHECK_GE(profile_stride, 1);
  CHECK_EQ(slopes.size(), obs.NumPoints());
  CHECK_EQ(roots.size(), obs.NumPoints());
  std::vector<double> floors(obs.profiles.size(), fallback);
  ParallelFor(obs.profiles.size(), threads, [&](size_t begin, size_t end) {
    std::vector<double> e, s;
    for (size_t j = begin; j < end; ++j) {
      if (j % static_cast<size_t>(profile_stride) != 0) continue;
      const ProfileObservation& po = obs.profiles[j];
      e.clear();
      s.clear();
      for (uint32_t i = po.begin; i < po.end; ++i) {
        if (!std::isfinite(roots[i]) || !std::isfinite(slopes[i])) continue;
        e.push_back(slopes[i] * (obs.v[i] - roots[i]));
        s.push_back(slopes[i]);
      }
      if (e.size() >= kMinProfileFloorPoints) floors[j] = ResidualFloor(e, s, sigma_v);
    }
  });
  return floors;
}

}  // namespace lpcal
