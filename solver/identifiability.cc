#include "solver/identifiability.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lpcal {

namespace {

int FixPreference(int param) {
  static const int kOrder[] = {kTheta, kCU, kCV, kDU, kDV, kK2, kP1, kP2, kK1, kAlpha, kL, kF};
  for (size_t i = 0; i < sizeof(kOrder) / sizeof(kOrder[0]); ++i) {
    if (kOrder[i] == param) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

std::vector<std::pair<int, double>> DirectionComponents(const Eigen::VectorXd& v,
                                                        const std::vector<int>& params) {
  std::vector<std::pair<int, double>> out;
  for (size_t a = 0; a < params.size(); ++a) {
    if (std::abs(v[a]) >= kDirectionComponent) out.push_back({params[a], v[a]});
  }
  std::sort(out.begin(), out.end(),
            [](const auto& x, const auto& y) { return std::abs(x.second) > std::abs(y.second); });
  return out;
}

int RecommendFix(const std::vector<std::pair<int, double>>& components) {
  int best = -1;
  for (const auto& [param, v] : components) {
    const int pref = FixPreference(param);
    if (pref >= 0 && (best < 0 || pref < FixPreference(best))) best = param;
  }
  if (best < 0 && !components.empty()) best = components.front().first;
  return best;
}

Identifiability AnalyzeIdentifiability(const CovarianceEstimate& c,
                                       const UncertaintyOptions& options) {
  Identifiability out;
  if (!c.computed) return out;
  out.computed = true;
  const int p = static_cast<int>(c.params.size());
  const Eigen::VectorXd& sv = c.normalized_singular_values;
  const double s_max = sv[0];
  for (int k = p - 1; k >= 0; --k) {  // weakest first
    const double rel = s_max > 0.0 ? sv[k] / s_max : 0.0;
    if (rel >= options.weak_threshold) break;
    WeakDirection d;
    d.singular_value = sv[k];
    d.relative = rel;
    d.null = rel < options.svd_threshold;
    d.components = DirectionComponents(c.singular_vectors.col(k), c.params);
    const int best = RecommendFix(d.components);
    d.recommend_fix = best;
    if (best >= 0 && std::find(out.recommend_fix.begin(), out.recommend_fix.end(), best) ==
                         out.recommend_fix.end()) {
      out.recommend_fix.push_back(best);
    }
    std::ostringstream w;
    w << (d.null ? "unobservable" : "nearly unobservable") << " direction (singular value " << rel
      << " of the largest): ";
    for (size_t i = 0; i < d.components.size(); ++i) {
      w << (i ? ", " : "") << ParamName(d.components[i].first) << " "
        << (d.components[i].second >= 0 ? "+" : "") << d.components[i].second;
    }
    w << " change together with almost no change of the residuals";
    if (best >= 0) w << "; fix " << ParamName(best);
    out.warnings.push_back(w.str());
    out.weak.push_back(std::move(d));
  }
  const Eigen::MatrixXd R = c.Correlation();
  for (int a = 0; a < p; ++a) {
    for (int b = a + 1; b < p; ++b) {
      if (std::abs(R(a, b)) > options.correlation_threshold) {
        out.correlated.push_back({c.params[a], c.params[b], R(a, b)});
      }
    }
  }
  return out;
}

}  // namespace lpcal
