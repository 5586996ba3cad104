// Which parameters the data cannot tell apart, from the singular value decomposition of the
// Jacobian with unit columns (solver/covariance.h: J_n = J N, singular values
// s_1 >= ... >= s_p, right singular vectors v_k; a component's unit is the change of that
// parameter that alone moves the residual vector by a norm of 1 mm, so parameters compare).
//
//   null direction:   s_k < svd_threshold * s_1   (left out of the covariance)
//   weak direction:   s_k < weak_threshold * s_1  (the parameters along v_k can trade against
//                     each other with almost no change of the residuals)
//   the parameters of a direction: those with |v_k,i| >= kDirectionComponent (covariance.h),
//                     largest first
//   correlated pair:  |rho_ab| > correlation_threshold in the chosen covariance
//
// For each weak direction one parameter is recommended to be fixed: the first of that
// direction's parameters in the order theta, cU, cV, dU, dV, k2, p1, p2, k1, alpha, L, f
// (the intrinsics that a datasheet or the optics' design gives, theta and the principal point
// first as the paper fixes them); a direction of extrinsics alone recommends its largest.
#ifndef LPCAL_SOLVER_IDENTIFIABILITY_H_
#define LPCAL_SOLVER_IDENTIFIABILITY_H_

#include <string>
#include <utility>
#include <vector>

#include "solver/calibration_options.h"
#include "solver/covariance.h"

namespace lpcal {

struct WeakDirection {
  double singular_value = 0.0;
  double relative = 0.0;  // s_k / s_1
  bool null = false;
  std::vector<std::pair<int, double>> components;  // parameter, component (weighted units)
  int recommend_fix = -1;                          // a parameter index
};

struct CorrelatedPair {
  int a = -1, b = -1;
  double rho = 0.0;
};

struct Identifiability {
  bool computed = false;
  std::vector<WeakDirection> weak;  // weakest first
  std::vector<CorrelatedPair> correlated;
  std::vector<int> recommend_fix;     // distinct, in the order of `weak`
  std::vector<std::string> warnings;  // plain words, one per weak direction
};

// The parameters of direction v (over `params`, unit columns): those with |v_a| >=
// kDirectionComponent, largest |v_a| first.
std::vector<std::pair<int, double>> DirectionComponents(const Eigen::VectorXd& v,
                                                        const std::vector<int>& params);

// The parameter of a direction to fix (the header's rule) from its components (parameter,
// component), largest |component| first; -1 if none.
int RecommendFix(const std::vector<std::pair<int, double>>& components);

Identifiability AnalyzeIdentifiability(const CovarianceEstimate& covariance,
                                       const UncertaintyOptions& options);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_IDENTIFIABILITY_H_
