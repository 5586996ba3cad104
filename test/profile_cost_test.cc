#include "solver/profile_cost.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "model/column_root.h"
#include "model/simulator.h"
#include "model/transform_chain.h"
#include "solver/point_residual.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

// One simulated profile crossing grooves (every column_step-th column), at parameters a
// little off the truth so that points sit on walls, bottoms, flats and blend zones.
struct Fixture {
  explicit Fixture(double sigma_v_px = 0.1, int column_step = 7) {
    SimulationOptions o = SmallSimulation("detection-only", 9);
    o.sigma_v_px = sigma_v_px;
    o.plan.resize(2);
    o.plan[1] = {"tilted", 110.0, 10.0, 5.0};
    const SimulationOutput sim = Simulate(o);
    const Scan& scan = sim.scans.scans[1];
    pose = scan.base_from_flange[3];
    const double* row = scan.Profile(3, o.width);
    for (int c = 0; c < o.width; c += column_step) {
      if (std::isnan(row[c])) continue;
      u.push_back(static_cast<uint16_t>(c));
      v.push_back(row[c]);
    }
    truth = o.truth;
    params = o.truth;
    params[kXSZ] += 0.7;
    params[kRZSZ] += 0.3;
    params[kF] += 0.05;
    params[kK1] = 0.02;
    params[kP1] = 0.001;
  }
  Rigid3<double> pose;
  std::vector<uint16_t> u;
  std::vector<double> v;
  ParamVector truth, params;
  PlateGeometry plate;
};

// Row i of a profile cost's residuals and Jacobians against a per-point reference functor
// at the same parameters: the same arithmetic in another order, so rounding only.
void ExpectRowMatchesReference(const ceres::CostFunction& ref, const double* const* params, int i,
                               const std::vector<double>& r, const std::vector<double>& r_only,
                               const std::vector<double>& j0, const std::vector<double>& j1,
                               const std::vector<double>& j2, double* value) {
  double a0[kNumIntrinsics], a1[6], a2[6];
  double* aj[3] = {a0, a1, a2};
  ASSERT_TRUE(ref.Evaluate(params, value, aj));
  EXPECT_NEAR(r[i], *value, 1e-9);
  EXPECT_NEAR(r_only[i], *value, 1e-9);
  for (int c = 0; c < kNumIntrinsics; ++c) {
    EXPECT_NEAR(j0[i * kNumIntrinsics + c], a0[c], 1e-7 * (1 + std::abs(a0[c])));
  }
  for (int c = 0; c < 6; ++c) {
    EXPECT_NEAR(j1[i * 6 + c], a1[c], 1e-9 * (1 + std::abs(a1[c])));
    EXPECT_NEAR(j2[i * 6 + c], a2[c], 1e-9 * (1 + std::abs(a2[c])));
  }
}

TEST(ProfileCostTest, MatchesPointResidualValuesAndJacobians) {
  Fixture f;
  ASSERT_GT(f.u.size(), 50u);
  for (double blend : {0.3, 0.01}) {
    ProfileCost cost(f.plate, f.pose, f.u.data(), f.v.data(), static_cast<int>(f.u.size()), blend);
    const int n = static_cast<int>(f.u.size());
    std::vector<double> r(n), j0(n * kNumIntrinsics), j1(n * 6), j2(n * 6);
    const double* params[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                               f.params.data() + kPlateOffset};
    double* jac[3] = {j0.data(), j1.data(), j2.data()};
    ASSERT_TRUE(cost.Evaluate(params, r.data(), jac));
    std::vector<double> r_only(n);
    ASSERT_TRUE(cost.Evaluate(params, r_only.data(), nullptr));
    for (int i = 0; i < n; ++i) {
      std::unique_ptr<ceres::CostFunction> ref(
          PointResidual::Create(f.plate, f.pose, f.u[i], f.v[i], blend));
      double e;
      ExpectRowMatchesReference(*ref, params, i, r, r_only, j0, j1, j2, &e);
    }
  }
}

// ceres::GradientChecker: the analytic Jacobian against central differences, for the
// per-profile cost (the one the solver uses) and for the reference functor.
TEST(ProfileCostTest, GradientChecker) {
  Fixture f;
  const double* params[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                             f.params.data() + kPlateOffset};
  // GradientChecker differentiates by Ridders' method, whose first step is
  // ridders_relative_initial_step_size * |x|: the default 1e-2 is 11 mm for Y_BR = 1153 mm,
  // far wider than a groove. 1e-6 starts it at ~1 um, where the plate is smooth.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;
  // A wide blend keeps every point's neighbourhood smooth at the probe's steps. Precision
  // 1e-3: components near 1e-6 (k2, theta at 0, stepped absolutely) carry ~1e-9 of rounding;
  // a wrong term in the chain rule shows as an O(1) relative error.
  ProfileCost cost(f.plate, f.pose, f.u.data(), f.v.data(), static_cast<int>(f.u.size()), 1.0);
  ceres::GradientChecker checker(&cost, static_cast<std::vector<const ceres::Manifold*>*>(nullptr),
                                 nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, 1e-3, &results)) << results.error_log;

  std::unique_ptr<ceres::CostFunction> point(
      PointResidual::Create(f.plate, f.pose, f.u[10], f.v[10], 1.0));
  ceres::GradientChecker point_checker(
      point.get(), static_cast<std::vector<const ceres::Manifold*>*>(nullptr), nd);
  EXPECT_TRUE(point_checker.Probe(params, 1e-3, &results)) << results.error_log;
}

// The per-point loss: hand-computed values, rho = r^2, C1 at the Huber corner.
TEST(PointLossTest, HandComputed) {
  double r, d;
  PointLoss::Huber(0.1).Apply(0.05, &r, &d);
  EXPECT_DOUBLE_EQ(r, 0.05);
  EXPECT_DOUBLE_EQ(d, 1.0);
  PointLoss::Huber(0.1).Apply(-0.3, &r, &d);  // rho = 2*0.1*0.3 - 0.01 = 0.05
  EXPECT_NEAR(r, -std::sqrt(0.05), 1e-15);
  EXPECT_NEAR(d, 0.1 / std::sqrt(0.05), 1e-15);
  EXPECT_NEAR(PointLoss::Huber(0.1).Rho(-0.3), 0.05, 1e-15);
  double r1, d1;
  PointLoss::Huber(0.1).Apply(0.1 + 1e-12, &r1, &d1);
  EXPECT_NEAR(r1, 0.1, 1e-11);
  EXPECT_NEAR(d1, 1.0, 1e-9);
  PointLoss::Gated(0.2).Apply(-0.5, &r, &d);
  EXPECT_DOUBLE_EQ(r, -0.2);
  EXPECT_DOUBLE_EQ(d, 0.0);
  PointLoss::Squared().Apply(7.0, &r, &d);
  EXPECT_DOUBLE_EQ(r, 7.0);
  // Cauchy c = 0.5 at e = -1.5: u = 9, rho = 0.25 ln 10 = 0.575646273, r = -sqrt(rho),
  // dr/de = |e| / (c sqrt(ln 10) 10) = 1.5 / (0.5 * 1.517427129 * 10) = 0.197703069.
  PointLoss::Cauchy(0.5).Apply(-1.5, &r, &d);
  EXPECT_NEAR(r * r, 0.25 * std::log(10.0), 1e-15);
  EXPECT_NEAR(r, -0.758713565, 1e-9);
  EXPECT_NEAR(d, 0.197703069, 1e-9);
  // Redescending: the influence r dr/de = e / (1 + u) is 0.15 at e = 1.5 against 0.5 under
  // Huber 0.5 (r dr/de = c), and 0.025 at e = 10 (c^2 / e nearly) against 0.5.
  PointLoss::Cauchy(0.5).Apply(10.0, &r, &d);
  EXPECT_NEAR(r * d, 10.0 / 401.0, 1e-15);
  // Near 0 it is the square: r = e (1 - u / 4 + ...), dr/de = 1 - 3 u / 4 + ...
  PointLoss::Cauchy(0.5).Apply(1e-6, &r, &d);
  EXPECT_NEAR(r, 1e-6, 1e-17);
  EXPECT_NEAR(d, 1.0, 1e-11);
  PointLoss::Cauchy(0.5).Apply(0.0, &r, &d);
  EXPECT_EQ(r, 0.0);
  EXPECT_EQ(d, 1.0);
}

// The n Gaussian quantiles at (j + 0.5) / n, by bisection on erfc: a sample with no sampling
// noise.
std::vector<double> GaussianQuantiles(int n) {
  std::vector<double> quantile(n);
  for (int j = 0; j < n; ++j) {
    const double p = (j + 0.5) / n;
    double lo = -10.0, hi = 10.0;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    quantile[j] = 0.5 * (lo + hi);
  }
  return quantile;
}

// Huber's per-point scale (solver/point_loss.h): c_i = sqrt((k sigma_v s_i)^2 + (k tau)^2) by
// hand, and tau recovered from residuals built to have it: e_i = sigma_i z_i with z_i the
// Gaussian quantiles at (j + 0.5) / n (no sampling noise), s_i spread over 0.3-0.8 mm/px as
// between flats and walls, sigma_v 0.1 px.
TEST(PointLossTest, PerPointHuberScale) {
  const PointLoss l = PointLoss::Huber(0.5, 0.3, 0.4, 0.0);  // k sigma_v 0.3 px, k tau 0.4 mm
  EXPECT_NEAR(l.AtSlope(1.0).scale, 0.5, 1e-15);             // sqrt(0.09 + 0.16)
  EXPECT_NEAR(l.AtSlope(-1.0).scale, 0.5, 1e-15);
  EXPECT_NEAR(l.AtSlope(0.0).scale, 0.4, 1e-15);
  EXPECT_EQ(l.AtSlope(std::nan("")).scale, 0.5);  // no slope: c
  const PointLoss capped = PointLoss::Huber(0.5, 0.3, 0.4, 0.45);
  EXPECT_EQ(capped.scale, 0.45);
  EXPECT_EQ(capped.AtSlope(1.0).scale, 0.45);
  EXPECT_NEAR(capped.AtSlope(0.0).scale, 0.4, 1e-15);
  EXPECT_EQ(PointLoss::Huber(0.5).AtSlope(2.0).scale, 0.5);  // one c for every point
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> slope(0.3, 0.8);
  const int n = 20001;
  std::vector<double> quantile = GaussianQuantiles(n);
  std::shuffle(quantile.begin(), quantile.end(), rng);
  for (double tau : {0.0, 0.02, 0.1}) {
    std::vector<double> e(n), s(n);
    for (int i = 0; i < n; ++i) {
      s[i] = slope(rng);
      e[i] = std::hypot(0.1 * s[i], tau) * quantile[i];
    }
    // The median of a finite set of exact quantiles, shuffled against the slopes: tau to 2 %
    // of the noise's own scale (0.05 mm), far finer than the factor 3 the loss puts on it.
    EXPECT_NEAR(ResidualFloor(e, s, 0.1), tau, 0.02 * std::hypot(0.05, tau)) << tau;
  }
}

// ResidualFloor returns the root itself, not a bisection step: the median of
// |e_i| / sqrt(sigma_v^2 s_i^2 + tau^2) at the returned tau is 0.6745 to rounding (counted
// here by hand), and residuals scaled by 1 + 1e-9 move tau by about as much (a bisection to
// a tolerance jumps by up to it when a step flips).
TEST(PointLossTest, FloorIsTheRootNotABisectionStep) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  std::uniform_real_distribution<double> slope(0.3, 0.8);
  std::vector<double> e(651), s(651);
  for (size_t i = 0; i < e.size(); ++i) {
    s[i] = slope(rng);
    e[i] = std::hypot(0.1 * s[i], 0.04) * z(rng);
  }
  const double tau = ResidualFloor(e, s, 0.1);
  ASSERT_GT(tau, 0.0);
  const double z50 = 0.6744897501960817;
  int below = 0, above = 0;  // standardized values below and above 0.6745 (beyond 1e-9)
  size_t m = e.size();       // the median point
  for (size_t i = 0; i < e.size(); ++i) {
    const double v = std::abs(e[i]) / std::sqrt(0.01 * s[i] * s[i] + tau * tau);
    below += v < z50 * (1.0 - 1e-9);
    above += v > z50 * (1.0 + 1e-9);
    if (std::abs(v / z50 - 1.0) <= 1e-9) m = i;
  }
  EXPECT_EQ(below, 325);  // 651 points: the median is the 326th, and it lies at 0.6745
  EXPECT_EQ(above, 325);
  ASSERT_LT(m, e.size());
  std::vector<double> scaled = e;
  for (double& x : scaled) x *= 1.0 + 1e-9;
  // tau^2 = e_m^2 / 0.6745^2 - sigma_v^2 s_m^2, so d tau / tau = (1 + sigma_v^2 s_m^2 / tau^2)
  // d e / e (1e-9 to 5e-9 here); to 1e-11, far above the rounding of 1e-16 over 1e-9.
  const double expected = (1.0 + 0.01 * s[m] * s[m] / (tau * tau)) * 1e-9;
  EXPECT_NEAR(ResidualFloor(scaled, s, 0.1) / tau - 1.0, expected, 1e-11);
}

// Each profile's own tau_j (solver/point_loss.h, ProfileResidualFloors): three profiles of
// residuals built as above with tau 0, 0.05 and 0.2 mm (2,001 points each, as the exact
// quantiles in a different order), one of 60 points (fewer than kMinProfileFloorPoints: the
// fallback), and a point without residual (NaN) left out. Every other profile with stride 2:
// the skipped ones get the fallback. ForProfile hands each profile its floor.
TEST(PointLossTest, EachProfileItsOwnFloor) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> slope(0.3, 0.8);
  const int n = 2001;
  std::vector<double> quantile = GaussianQuantiles(n);
  const std::vector<double> taus = {0.0, 0.05, 0.2};
  // Each point's detection residual d = s (v - v^) with the root v^ = 0 and v = d / s.
  Observations obs;
  std::vector<double> s, roots;
  auto add_profile = [&](int points, double tau) {
    ProfileObservation po;
    po.begin = static_cast<uint32_t>(obs.v.size());
    std::shuffle(quantile.begin(), quantile.end(), rng);
    for (int i = 0; i < points; ++i) {
      s.push_back(slope(rng));
      obs.v.push_back(std::hypot(0.1 * s.back(), tau) * quantile[i % n] / s.back());
      roots.push_back(0.0);
    }
    po.end = static_cast<uint32_t>(obs.v.size());
    po.profile = static_cast<int>(obs.profiles.size());
    obs.profiles.push_back(po);
  };
  for (double tau : taus) add_profile(n, tau);
  add_profile(60, 0.2);
  obs.v.push_back(0.0);  // a point of the last profile without a root
  s.push_back(0.5);
  roots.push_back(std::nan(""));
  obs.profiles.back().end += 1;
  const double fallback = 0.123;
  for (int threads : {1, 2}) {
    const std::vector<double> floors =
        ProfileResidualFloors(obs, s, roots, 0.1, fallback, 1, threads);
    ASSERT_EQ(floors.size(), 4u);
    for (size_t j = 0; j < taus.size(); ++j) {
      // The median of 2,001 exact quantiles, shuffled against the slopes: within 3 % of the
      // noise's scale (0.05 mm) and tau_j together (the test above: 2 % at 20,001 points).
      EXPECT_NEAR(floors[j], taus[j], 0.03 * std::hypot(0.05, taus[j])) << j;
    }
    EXPECT_EQ(floors[3], fallback);
  }
  const std::vector<double> strided = ProfileResidualFloors(obs, s, roots, 0.1, fallback, 2, 2);
  EXPECT_NEAR(strided[0], 0.0, 0.03 * std::hypot(0.05, 0.0));  // the tolerance above
  EXPECT_EQ(strided[1], fallback);
  EXPECT_NEAR(strided[2], 0.2, 0.03 * std::hypot(0.05, 0.2));
  EXPECT_EQ(strided[3], fallback);
  PointLoss loss = PointLoss::Huber(0.5, 0.3, 0.9, 0.0);  // k sigma_v 0.3 px, k tau 0.9 mm
  loss.profile_floor_mm = std::make_shared<const std::vector<double>>(std::vector<double>{0.4});
  EXPECT_NEAR(loss.ForProfile(0).AtSlope(1.0).scale, 0.5, 1e-15);  // sqrt(0.09 + 0.16)
  EXPECT_NEAR(loss.ForProfile(1).AtSlope(0.0).scale, 0.9, 1e-15);  // beyond: floor_mm
  EXPECT_FALSE(loss.ForProfile(0).profile_floor_mm);
}

// With a Huber loss the block's residuals are r(e_i) and the Jacobian is dr/de * de/dp,
// point by point (not a loss on the block's norm): checked against the squared block and by
// GradientChecker.
TEST(ProfileCostTest, HuberAndCauchyPerPoint) {
  Fixture f;
  const int n = static_cast<int>(f.u.size());
  const double c = 0.05;
  for (const PointLoss& loss : {PointLoss::Huber(c), PointLoss::Cauchy(c)}) {
    ProfileCost plain(f.plate, f.pose, f.u.data(), f.v.data(), n, 0.3);
    ProfileCost huber(f.plate, f.pose, f.u.data(), f.v.data(), n, 0.3, loss);
    const double* params[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                               f.params.data() + kPlateOffset};
    std::vector<double> e(n), r(n), je(n * 6), jr(n * 6);
    double* jac_e[3] = {nullptr, je.data(), nullptr};
    double* jac_r[3] = {nullptr, jr.data(), nullptr};
    ASSERT_TRUE(plain.Evaluate(params, e.data(), jac_e));
    ASSERT_TRUE(huber.Evaluate(params, r.data(), jac_r));
    int outside = 0;
    for (int i = 0; i < n; ++i) {
      double rr, d;
      loss.Apply(e[i], &rr, &d);
      EXPECT_NEAR(r[i], rr, 1e-12);
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(jr[i * 6 + k], d * je[i * 6 + k], 1e-9);
      outside += std::abs(e[i]) > c ? 1 : 0;
    }
    EXPECT_GT(outside, 5);
    EXPECT_LT(outside, n);
    ceres::NumericDiffOptions nd;
    nd.ridders_relative_initial_step_size = 1e-6;  // see GradientChecker above
    ceres::GradientChecker checker(&huber,
                                   static_cast<std::vector<const ceres::Manifold*>*>(nullptr), nd);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(params, 1e-3, &results)) << results.error_log;
  }
}

// The detection form against its per-point autodiff reference (values, Jacobians, and the
// evaluation without Jacobians), with scales taken at other parameters than the evaluation's.
TEST(ProfileCostTest, DetectionFormMatchesReference) {
  Fixture f;
  const int n = static_cast<int>(f.u.size());
  for (double blend : {0.3, 0.01}) {
    ProfileCost height(f.plate, f.pose, f.u.data(), f.v.data(), n, blend);
    const double* at_start[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                                 f.params.data() + kPlateOffset};
    std::vector<double> scales(n);
    height.DetectionScales(at_start, scales.data());
    ParamVector moved = f.params;
    moved[kF] += 0.01;
    moved[kRXSZ] -= 0.05;
    moved[kZBR] += 0.1;
    const double* params[3] = {moved.data(), moved.data() + kHandEyeOffset,
                               moved.data() + kPlateOffset};
    ProfileCost cost(f.plate, f.pose, f.u.data(), f.v.data(), n, blend, PointLoss::Squared(),
                     scales.data());
    std::vector<double> r(n), r_only(n), j0(n * kNumIntrinsics), j1(n * 6), j2(n * 6);
    double* jac[3] = {j0.data(), j1.data(), j2.data()};
    ASSERT_TRUE(cost.Evaluate(params, r.data(), jac));
    ASSERT_TRUE(cost.Evaluate(params, r_only.data(), nullptr));
    int moved_points = 0;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(scales[i])) << i;
      // One pixel of v is ~0.44 mm of depth (docs/model.md), of height 0.3-0.8 mm on this
      // profile's flats and walls: a scale far outside is a wrong root or slope.
      EXPECT_GT(std::abs(scales[i]), 0.2) << i;
      EXPECT_LT(std::abs(scales[i]), 1.5) << i;
      std::unique_ptr<ceres::CostFunction> ref(
          PointDetectionResidual::Create(f.plate, f.pose, f.u[i], f.v[i], scales[i], blend));
      double d;  // the same root as the cost's
      ExpectRowMatchesReference(*ref, params, i, r, r_only, j0, j1, j2, &d);
      moved_points += std::abs(d) > 0.01 ? 1 : 0;
    }
    EXPECT_GT(moved_points, n / 2);  // the moved parameters leave real residuals to compare
  }
}

// Roots handed from one cost to another (RootsKept, WarmStart: the final stage's to the
// covariance's, solver/covariance.h) start Newton near the root: the roots and scales found
// are those of a cold start from the detections, to Newton's tolerance. The start is the
// roots at parameters 1e-3 mm / 1e-4 deg away (a last rejected step's size), in float as they
// are handed over. Tolerances: the root to 1e-8 px (Newton's error after its last step is
// ~(e''/2e') dv^2 with |dv| < 1e-4 px, model/column_root.h; measured worst 6e-11 px at both
// blends); the scale is e' at the last iterate, within 1e-4 px of the root for either start,
// so the two differ by up to |e''| 1e-4 px: 1e-4 relative (measured worst 1.3e-6). A wrong
// root (another groove wall) differs by whole pixels, a wrong slope by its size.
TEST(ProfileCostTest, WarmStartedRootsAreTheColdOnes) {
  Fixture f;
  const int n = static_cast<int>(f.u.size());
  for (double blend : {0.3, 0.005}) {
    const double* at[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                           f.params.data() + kPlateOffset};
    ParamVector near = f.params;
    near[kXSZ] += 1e-3;
    near[kRZBR] += 1e-4;
    const double* at_near[3] = {near.data(), near.data() + kHandEyeOffset,
                                near.data() + kPlateOffset};
    std::vector<double> s_cold(n), r_cold(n), s_near(n), r_near(n), kept(n);
    ProfileCost cold(f.plate, f.pose, f.u.data(), f.v.data(), n, blend, PointLoss::Squared(),
                     s_cold.data());
    cold.DetectionScales(at, s_cold.data(), r_cold.data());
    ProfileCost last(f.plate, f.pose, f.u.data(), f.v.data(), n, blend, PointLoss::Squared(),
                     s_near.data());
    last.DetectionScales(at_near, s_near.data(), r_near.data());
    last.RootsKept(kept.data());
    std::vector<float> handed(n);
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(kept[i] == r_near[i] || (std::isnan(kept[i]) && std::isnan(r_near[i]))) << i;
      handed[i] = static_cast<float>(kept[i]);
    }
    std::vector<double> s_warm(n), r_warm(n);
    ProfileCost warm(f.plate, f.pose, f.u.data(), f.v.data(), n, blend, PointLoss::Squared(),
                     s_warm.data());
    warm.WarmStart(handed.data());
    warm.DetectionScales(at, s_warm.data(), r_warm.data());
    double worst_root = 0.0, worst_scale = 0.0;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::isfinite(r_cold[i]), std::isfinite(r_warm[i])) << i;
      if (!std::isfinite(r_cold[i])) continue;
      worst_root = std::max(worst_root, std::abs(r_warm[i] - r_cold[i]));
      worst_scale = std::max(worst_scale, std::abs(s_warm[i] / s_cold[i] - 1.0));
    }
    EXPECT_LE(worst_root, 1e-8) << "blend " << blend;
    EXPECT_LE(worst_scale, 1e-4) << "blend " << blend;
    // And an evaluation at `at` from the warm roots gives the cold one's residuals.
    std::vector<double> res_cold(n), res_warm(n);
    ASSERT_TRUE(cold.Evaluate(at, res_cold.data(), nullptr));
    ASSERT_TRUE(warm.Evaluate(at, res_warm.data(), nullptr));
    for (int i = 0; i < n; ++i) {
      // Both costs carry their own scales (cold's and warm's, 1e-4 apart at most) into
      // d = s (v - v^): 1e-4 of d, plus the roots' 1e-8 px times ~0.4 mm/px.
      EXPECT_NEAR(res_warm[i], res_cold[i], 1e-8 + 1e-4 * std::abs(res_cold[i])) << i;
    }
  }
}

// GradientChecker on the detection form: central differences re-solve every root, so this
// checks the implicit derivative (s / e') de/dp against the residual itself.
TEST(ProfileCostTest, DetectionFormGradientChecker) {
  Fixture f;
  const int n = static_cast<int>(f.u.size());
  const double* params[3] = {f.params.data(), f.params.data() + kHandEyeOffset,
                             f.params.data() + kPlateOffset};
  ProfileCost height(f.plate, f.pose, f.u.data(), f.v.data(), n, 1.0);
  std::vector<double> scales(n);
  height.DetectionScales(params, scales.data());
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;  // see GradientChecker above
  for (const PointLoss& loss :
       {PointLoss::Squared(), PointLoss::Huber(0.05), PointLoss::Cauchy(0.05)}) {
    ProfileCost cost(f.plate, f.pose, f.u.data(), f.v.data(), n, 1.0, loss, scales.data());
    ceres::GradientChecker checker(&cost,
                                   static_cast<std::vector<const ceres::Manifold*>*>(nullptr), nd);
    ceres::GradientChecker::ProbeResults results;
    // Every probe re-solves the roots, which adds ~1e-10 of absolute error to the central
    // differences; theta's column (theta at 0) is ~1e-7 on some points, so 1e-2 (measured:
    // 2.3e-3 worst, every other component 7.1e-4 at most). A wrong chain-rule term is O(1).
    EXPECT_TRUE(checker.Probe(params, 1e-2, &results)) << results.error_log;
  }
}

// The point of the detection form: at the true parameters it is linear in the detection
// noise, d = s delta, where the height residual is not (e = e' delta + e'' delta^2 / 2 + ...).
// Noise-free detections (the simulator agrees with the chain to ~1e-9 mm) moved by a known
// delta of +-0.8 px.
TEST(ProfileCostTest, DetectionFormIsLinearInTheDetectionNoise) {
  const Fixture f(0.0, 5);
  const std::vector<uint16_t>& u = f.u;
  const std::vector<double>& v_true = f.v;
  const int n = static_cast<int>(u.size());
  ASSERT_GT(n, 50);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.8, 0.8);
  std::vector<double> delta(n), v(n);
  for (int i = 0; i < n; ++i) {
    delta[i] = noise(rng);
    v[i] = v_true[i] + delta[i];
  }
  const double blend = 0.005;
  const double* params[3] = {f.truth.data(), f.truth.data() + kHandEyeOffset,
                             f.truth.data() + kPlateOffset};
  ProfileCost height(f.plate, f.pose, u.data(), v.data(), n, blend);
  std::vector<double> scales(n), d(n), e(n);
  height.DetectionScales(params, scales.data());
  ProfileCost detection(f.plate, f.pose, u.data(), v.data(), n, blend, PointLoss::Squared(),
                        scales.data());
  ASSERT_TRUE(detection.Evaluate(params, d.data(), nullptr));
  ASSERT_TRUE(height.Evaluate(params, e.data(), nullptr));
  double worst_detection = 0.0, worst_height = 0.0;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(std::isfinite(scales[i]));
    worst_detection = std::max(worst_detection, std::abs(d[i] - scales[i] * delta[i]));
    worst_height = std::max(worst_height, std::abs(e[i] - scales[i] * delta[i]));
  }
  // The simulator's agreement with the chain (~1e-9 mm) and Newton's tolerance; measured
  // 2.8e-12 mm. (A point inside a blend band, ~4 um wide at b = 0.005 mm, would add up to
  // b/4; none of these lies in one.)
  EXPECT_LT(worst_detection, 1e-8);
  // The height residual's higher-order terms, which the detection form removes: measured
  // 3.3e-3 mm here; 1e-4 keeps the test able to tell the two forms apart.
  EXPECT_GT(worst_height, 1e-4);
}

// The detection form's roots kept between evaluations (solver/profile_cost.h): at the same
// parameters they are reused, at others Newton starts from them. Against a fresh cost (every
// root from its detection) at parameters moved as an LM step would move them: the residuals
// and Jacobians agree to 1e-9 (a root is converged to ~1e-11 px, kColumnRootTolerancePx's
// quadratic error, model/column_root.h; 1e-9 mm leaves a factor 100 on the largest slopes of
// a few mm/px), with and without Jacobians (the reused roots: the value and the Jacobian path
// differ only by rounding); the Jacobians to 2e-5 relative: their factor s / e' takes e' at
// Newton's last iterate, within one step (< 1e-4 px) of the root, whichever the start, so
// they differ by e''/e' times that step: 3e-7 relative on flats and walls (e''/e' ~ 3e-3 per
// px, column_root.h), measured up to 1.4e-6 on this fixture's points in the 5 um blend zones.
TEST(ProfileCostTest, KeptRootsGiveTheColdStartsResiduals) {
  const Fixture fx;
  const PlateSurface surface(0.005);
  const int n = static_cast<int>(fx.u.size());
  std::vector<double> scales(n);
  const ProfileCost probe(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface);
  ParamVector p = fx.params;
  const double* at[3] = {p.data() + kIntrinsicOffset, p.data() + kHandEyeOffset,
                         p.data() + kPlateOffset};
  probe.DetectionScales(at, scales.data());
  const ProfileCost kept(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface,
                         PointLoss::Squared(), scales.data());
  std::vector<double> r(n), r2(n), j0(n * kNumIntrinsics), j1(n * kPoseSize), j2(n * kPoseSize);
  double* jac[3] = {j0.data(), j1.data(), j2.data()};
  ASSERT_TRUE(kept.Evaluate(at, r.data(), nullptr));
  // A step: 0.05 mm, 0.01 deg and 1e-4 of f.
  p[kXSZ] += 0.05;
  p[kRYBR] += 0.01;
  p[kF] += 1e-4 * p[kF];
  ASSERT_TRUE(kept.Evaluate(at, r.data(), nullptr));  // warm: from the roots kept
  ASSERT_TRUE(kept.Evaluate(at, r2.data(), jac));     // the same parameters: reused
  const ProfileCost cold(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface,
                         PointLoss::Squared(), scales.data());
  std::vector<double> rc(n), c0(n * kNumIntrinsics), c1(n * kPoseSize), c2(n * kPoseSize);
  double* cjac[3] = {c0.data(), c1.data(), c2.data()};
  ASSERT_TRUE(cold.Evaluate(at, rc.data(), cjac));
  int moved = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(r[i], rc[i], 1e-9) << i;
    EXPECT_NEAR(r2[i], rc[i], 1e-9) << i;
    moved += std::abs(rc[i]) > 1e-6;
  }
  EXPECT_GT(moved, n / 2);  // the step moved the residuals: the roots had to be found again
  for (size_t k = 0; k < j0.size(); ++k) EXPECT_NEAR(j0[k], c0[k], 2e-5 * (1e-3 + std::abs(c0[k])));
  for (size_t k = 0; k < j1.size(); ++k) EXPECT_NEAR(j1[k], c1[k], 2e-5 * (1e-3 + std::abs(c1[k])));
  for (size_t k = 0; k < j2.size(); ++k) EXPECT_NEAR(j2[k], c2[k], 2e-5 * (1e-3 + std::abs(c2[k])));
}

// Newton's start from the columns before a point (profile_cost.h, "Newton's start"): on a
// profile of consecutive columns (with a gap of three, where the runs break), the roots of a
// cold evaluation (no roots kept: the trail's rows extrapolated), of one after a step (the
// kept roots' shifts carried on) and of one whose kept roots are partly missing (every fifth
// NaN) are each point's own, found independently from its detection (FindColumnRoot from
// v_i, model/column_root.h), at both blends. Tolerance: 1e-7 px, Newton's error after a last
// step below kColumnRootTolerancePx, (e''/2e') 1e-8 px^2, with e''/e' up to ~10 per px inside
// a blend band (measured worst 8.8e-10 px, at the 0.3 mm blend; 8e-11 at 0.005 mm); a start
// that led Newton to another groove wall, or lost a root, differs by pixels or in found-ness.
TEST(ProfileCostTest, TrailStartsFindEachPointsOwnRoot) {
  Fixture fx(0.1, 1);
  ASSERT_GT(fx.u.size(), 400u);
  fx.u.erase(fx.u.begin() + 200, fx.u.begin() + 203);
  fx.v.erase(fx.v.begin() + 200, fx.v.begin() + 203);
  const int n = static_cast<int>(fx.u.size());
  for (double blend : {0.3, 0.005}) {
    const PlateSurface surface(blend);
    ParamVector p = fx.params;
    ParamVector q = p;  // a step: 0.05 mm, 0.01 deg and 1e-4 of f
    q[kXSZ] += 0.05;
    q[kRYBR] += 0.01;
    q[kF] += 1e-4 * q[kF];
    auto expect_own_roots = [&](const ParamVector& x, const std::vector<double>& roots,
                                const char* what) {
      const Rigid3<double> plate_from_sensor =
          PlateFromSensor(x.data() + kHandEyeOffset, x.data() + kPlateOffset, fx.pose);
      int found = 0;
      double worst = 0.0;
      for (int i = 0; i < n; ++i) {
        const ColumnRoot ref =
            FindColumnRoot(fx.plate, surface, x.data(), plate_from_sensor, fx.u[i], fx.v[i]);
        ASSERT_EQ(ref.found, std::isfinite(roots[i])) << what << " point " << i;
        if (!ref.found) continue;
        ++found;
        worst = std::max(worst, std::abs(roots[i] - ref.v));
      }
      EXPECT_GT(found, n * 9 / 10) << what;
      EXPECT_LE(worst, 1e-7) << what << ", blend " << blend;
    };
    const double* at[3] = {p.data(), p.data() + kHandEyeOffset, p.data() + kPlateOffset};
    const double* at_q[3] = {q.data(), q.data() + kHandEyeOffset, q.data() + kPlateOffset};
    std::vector<double> scales(n), roots(n);
    const ProfileCost probe(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface);
    probe.DetectionScales(at, scales.data(), roots.data());
    expect_own_roots(p, roots, "cold");
    const ProfileCost cost(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface,
                           PointLoss::Squared(), scales.data());
    std::vector<double> r(n);
    ASSERT_TRUE(cost.Evaluate(at, r.data(), nullptr));
    ASSERT_TRUE(cost.Evaluate(at_q, r.data(), nullptr));  // from the roots kept at p
    cost.RootsKept(roots.data());
    expect_own_roots(q, roots, "after a step");
    std::vector<float> handed(n);
    for (int i = 0; i < n; ++i) handed[i] = i % 5 == 0 ? NAN : static_cast<float>(roots[i]);
    const ProfileCost partial(fx.plate, fx.pose, fx.u.data(), fx.v.data(), n, surface,
                              PointLoss::Squared(), scales.data());
    partial.WarmStart(handed.data());
    std::vector<double> s2(n);
    partial.DetectionScales(at, s2.data(), roots.data());
    expect_own_roots(p, roots, "partly kept");
  }
}

// RootTrail::Start by hand: columns 10, 11, 12 with rows 100.0, 100.5, 101.2 (shifts 0.01,
// 0.02, 0.04) give column 13 the shift carried on, kept + 2 (0.04) - 0.02 = kept + 0.06; with
// no kept root the rows' quadratic extrapolation 3 (101.2) - 3 (100.5) + 100.0 = 102.1; with
// two columns only the line 2 (101.2) - 100.5 = 101.9; nothing (NaN) for column 14 (a gap)
// or after a gap in the trail itself.
TEST(RootTrailTest, StartsByHand) {
  RootTrail t;
  EXPECT_TRUE(std::isnan(t.Start(10.0, 5.0)));
  t.Push(10.0, 100.0, 0.01);
  t.Push(11.0, 100.5, 0.02);
  EXPECT_DOUBLE_EQ(t.Start(12.0, std::nan("")), 2 * 100.5 - 100.0);
  t.Push(12.0, 101.2, 0.04);
  EXPECT_DOUBLE_EQ(t.Start(13.0, 7.0), 7.0 + 0.06);
  EXPECT_DOUBLE_EQ(t.Start(13.0, std::nan("")), 102.1);
  EXPECT_TRUE(std::isnan(t.Start(14.0, 7.0)));
  RootTrail gap;
  gap.Push(10.0, 100.0, 0.01);
  gap.Push(12.0, 101.2, 0.04);
  gap.Push(13.0, 101.9, 0.05);
  EXPECT_DOUBLE_EQ(gap.Start(14.0, std::nan("")), 2 * 101.9 - 101.2);  // 10 is not 11
  gap.Push(14.0, 102.6, std::nan(""));
  EXPECT_DOUBLE_EQ(gap.Start(15.0, 7.0), 3 * 102.6 - 3 * 101.9 + 101.2);  // a shift missing
}

// What the start's saving rests on: along this simulated profile of consecutive columns the
// trail's start, built from the exact roots (FindColumnRoot from each detection) of the
// columns before, lies within Newton's tolerance of the point's root for most points, so one
// Newton step finds it — cold (the rows extrapolated) and after a step (the shifts carried
// on). Measured 552 and 604 of the 657 points with a start (0.84, 0.92; this fixture's lens
// distortion, k1 = 0.02, bends the rows more than the presets'); 0.6 leaves room, while the
// kept root or the detection as the start gives none (measured 0 of 659 either way).
TEST(RootTrailTest, StartsLieWithinNewtonsTolerance) {
  const Fixture fx(0.1, 1);
  const int n = static_cast<int>(fx.u.size());
  const PlateSurface surface(0.005);
  ParamVector p = fx.params, q = fx.params;
  q[kXSZ] += 0.05;
  q[kRYBR] += 0.01;
  auto roots_at = [&](const ParamVector& x) {
    const Rigid3<double> plate_from_sensor =
        PlateFromSensor(x.data() + kHandEyeOffset, x.data() + kPlateOffset, fx.pose);
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) {
      const ColumnRoot r =
          FindColumnRoot(fx.plate, surface, x.data(), plate_from_sensor, fx.u[i], fx.v[i]);
      v[i] = r.found ? r.v : std::nan("");
    }
    return v;
  };
  const std::vector<double> at_p = roots_at(p), at_q = roots_at(q);
  for (const bool step : {false, true}) {
    RootTrail t;
    int started = 0, within = 0;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(at_q[i]) || !std::isfinite(at_p[i])) continue;
      const double kept = step ? at_p[i] : std::nan("");
      const double start = t.Start(fx.u[i], kept);
      if (std::isfinite(start)) {
        ++started;
        within += std::abs(start - at_q[i]) < kColumnRootTolerancePx;
      }
      t.Push(fx.u[i], at_q[i], at_q[i] - kept);
    }
    ASSERT_GT(started, n * 9 / 10);
    EXPECT_GT(within, 0.6 * started) << (step ? "after a step" : "cold");
  }
}

}  // namespace
}  // namespace lpcal
