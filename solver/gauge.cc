#include "solver/gauge.h"

#include <glog/logging.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/covariance.h"
#include "solver/identifiability.h"

namespace lpcal {

std::vector<GaugeHold> FindGauge(const Eigen::MatrixXd& R, const ParamFlags& free,
                                 double svd_threshold, double gauge_threshold,
                                 const std::vector<int>& prefer) {
  CHECK_EQ(R.cols(), kNumParams);
  std::vector<GaugeHold> holds;
  if (!(gauge_threshold > 0.0)) return holds;
  ParamFlags left = free;
  for (;;) {
    std::vector<int> params;
    for (int i = 0; i < kNumParams; ++i) {
      if (left[i]) params.push_back(i);
    }
    const int p = static_cast<int>(params.size());
    if (p < 2) break;  // one column is a direction of its own: null only if it is zero
    Eigen::MatrixXd Jn(R.rows(), p);
    for (int a = 0; a < p; ++a) {
      const double norm = R.col(params[a]).norm();
      Jn.col(a) =
          norm > 0.0 ? Eigen::VectorXd(R.col(params[a]) / norm) : Eigen::VectorXd::Zero(R.rows());
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jn, Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();  // descending
    const double relative = s[0] > 0.0 ? s[p - 1] / s[0] : 0.0;
    if (!(relative < gauge_threshold)) break;
    GaugeHold hold;
    hold.relative = relative;
    hold.null = relative < svd_threshold;
    hold.components = DirectionComponents(svd.matrixV().col(p - 1), params);
    for (int q : prefer) {
      for (const auto& [param, v] : hold.components) {
        if (param == q && hold.param < 0) hold.param = q;
      }
    }
    if (hold.param < 0) hold.param = RecommendFix(hold.components);
    CHECK_GE(hold.param, 0);  // the unit vector has a component >= 1/sqrt(p) > 0.1 for p < 100
    left[hold.param] = false;
    holds.push_back(std::move(hold));
  }
  return holds;
}

std::string DescribeGaugeHold(const GaugeHold& hold, double gauge_threshold) {
  std::ostringstream w;
  w.precision(3);
  w << ParamName(hold.param) << " held at its start value " << hold.value << " "
    << ParamTable()[hold.param].unit << " by the solve: ";
  for (size_t i = 0; i < hold.components.size(); ++i) {
    w << (i ? ", " : "") << ParamName(hold.components[i].first) << " "
      << (hold.components[i].second >= 0 ? "+" : "") << hold.components[i].second;
  }
  w << " change together with almost no change of the residuals (singular value " << hold.relative
    << " of the largest where the search ran, below solver.gauge_threshold " << gauge_threshold
    << "; the fit would crawl along it without converging); ";
  if (hold.null) {
    w << "exactly unobservable at the solution too, so " << ParamName(hold.param) << " has no std";
  } else {
    w << "at the solution only nearly unobservable, so " << ParamName(hold.param)
      << " keeps the (large) std of the direction left free";
  }
  w << "; fix " << ParamName(hold.param) << " in the configuration at a known value";
  return w.str();
}

}  // namespace lpcal
