// Covariance (solver/covariance.h) and identifiability (solver/identifiability.h):
// closed-form linear models, Ceres' own covariance on a small calibration, and the theta
// degeneracy named on a constructed case.
#include "solver/covariance.h"

#include <ceres/covariance.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <functional>
#include <random>

#include "model/simulator.h"
#include "model/transform_chain.h"
#include "solver/calibrate.h"
#include "solver/identifiability.h"
#include "solver/lm_calibration.h"
#include "solver/observations.h"
#include "solver/point_loss.h"
#include "solver/profile_cost.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

constexpr int P = kNumParams;

// A linear model y = A x + sum_k Z_k eta_k + eps over `free` columns of A (the others zero),
// in clusters of `per_cluster` rows, eta_k ~ N(0, diag(u)), eps ~ N(0, sigma^2).
struct LinearModel {
  Eigen::MatrixXd A;               // N x P
  std::vector<Eigen::MatrixXd> Z;  // per cluster, per_cluster x 6
  int per_cluster = 0;
};

LinearModel MakeModel(int clusters, int per_cluster, const std::vector<int>& free, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  LinearModel m;
  m.per_cluster = per_cluster;
  const int N = clusters * per_cluster;
  m.A = Eigen::MatrixXd::Zero(N, P);
  // Rows of a cluster alike (a scan's points see the parameters alike), unequal column scales.
  for (int k = 0; k < clusters; ++k) {
    for (int c : free) {
      const double shared = n01(rng);
      for (int i = k * per_cluster; i < (k + 1) * per_cluster; ++i) {
        m.A(i, c) = (shared + 0.3 * n01(rng)) * (1.0 + c);
      }
    }
  }
  for (int k = 0; k < clusters; ++k) {
    Eigen::MatrixXd z(per_cluster, 6);
    for (int i = 0; i < per_cluster; ++i) {
      for (int j = 0; j < 6; ++j) z(i, j) = n01(rng) + (j == 0 ? 1.0 : 0.0);  // a shared offset
    }
    m.Z.push_back(z);
  }
  return m;
}

// The sums of covariance.h for residuals r of a fit of y.
InformationSums Sums(const LinearModel& m, const Eigen::VectorXd& r, const Eigen::VectorXd& u) {
  InformationSums s;
  s.H = m.A.transpose() * m.A;
  s.B = Eigen::MatrixXd::Zero(P, P);
  for (size_t k = 0; k < m.Z.size(); ++k) {
    const Eigen::MatrixXd Ak = m.A.middleRows(k * m.per_cluster, m.per_cluster);
    const Eigen::MatrixXd C = Ak.transpose() * m.Z[k];
    s.B += C * u.asDiagonal() * C.transpose();
    s.trace_robot += (u.asDiagonal() * (m.Z[k].transpose() * m.Z[k])).trace();
  }
  s.sum_sq = r.squaredNorm();
  s.points = r.size();
  return s;
}

ParamFlags Flags(const std::vector<int>& free) {
  ParamFlags f{};
  for (int c : free) f[c] = true;
  return f;
}

ParamVector Ones() {
  ParamVector w;
  w.fill(1.0);
  return w;
}

// Independent noise: C_ind = s^2 (A^T A)^-1 exactly.
TEST(CovarianceTest, LinearModelClosedForm) {
  const std::vector<int> free = {0, 3, 5, 12, 20};
  const LinearModel m = MakeModel(10, 50, free, 7);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::VectorXd y(m.A.rows());
  for (int i = 0; i < y.size(); ++i) y[i] = 0.3 * n01(rng);
  Eigen::MatrixXd Af(m.A.rows(), free.size());
  for (size_t a = 0; a < free.size(); ++a) Af.col(a) = m.A.col(free[a]);
  const Eigen::VectorXd x = Af.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd r = y - Af * x;
  UncertaintyOptions o;
  o.u_robot_mm = o.u_robot_deg = o.u_jitter_mm = 0.0;
  const CovarianceEstimate c =
      CovarianceFromInformation(Sums(m, r, Eigen::VectorXd::Zero(6)), Flags(free), Ones(), o);
  ASSERT_TRUE(c.computed);
  EXPECT_EQ(c.rank, 5);
  const double s2 = r.squaredNorm() / (r.size() - 5.0);
  const Eigen::MatrixXd expected = s2 * (Af.transpose() * Af).inverse();
  EXPECT_LT((c.independent - expected).norm(), 1e-10 * expected.norm());
  // Without robot error the robot estimate is the independent one.
  EXPECT_LT((c.robot - c.independent).norm(), 1e-10 * expected.norm());
}

// `draws` least-squares fits over the `free` columns of A, of data y = draw(): each fit's
// estimate (a row of xs), its sample std per column (spread), and the first fit's residuals.
struct Refits {
  Eigen::MatrixXd xs;
  Eigen::VectorXd spread;
  Eigen::VectorXd first_r;
};

Refits Refit(const Eigen::MatrixXd& A, const std::vector<int>& free, int draws,
             const std::function<Eigen::VectorXd()>& draw) {
  Eigen::MatrixXd Af(A.rows(), free.size());
  for (size_t a = 0; a < free.size(); ++a) Af.col(a) = A.col(free[a]);
  const auto qr = Af.colPivHouseholderQr();
  Refits f;
  f.xs.resize(draws, free.size());
  for (int d = 0; d < draws; ++d) {
    const Eigen::VectorXd y = draw();
    const Eigen::VectorXd x = qr.solve(y);
    f.xs.row(d) = x.transpose();
    if (d == 0) f.first_r = y - Af * x;
  }
  const Eigen::RowVectorXd mean = f.xs.colwise().mean();
  f.spread.resize(free.size());
  for (size_t a = 0; a < free.size(); ++a) {
    f.spread[a] = std::sqrt((f.xs.col(a).array() - mean[a]).square().sum() / (draws - 1));
  }
  return f;
}

// Clustered errors: the robot estimate matches the spread of 2000 least-squares fits of
// re-drawn data (each std to 6 %: 2000 draws give a std's std of 1.6 %), while the
// independent estimate is far too small.
// A fixed parameter's stated u, by hand: y_i = x_f + i x_q (i = 1, 2, 3), x_f free (f),
// x_q fixed (cU) with u_q = 0.5. The fit is x_f = mean(y - i x_q), so dx_f/dx_q = -mean(i)
// = -2 and the stated variance of x_f is (2 * 0.5)^2 = 1, added to both estimates.
TEST(CovarianceTest, StatedUncertaintyByHand) {
  InformationSums s;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, P);
  A.col(kF) << 1, 1, 1;
  A.col(kCU) << 1, 2, 3;
  s.H = A.transpose() * A;
  s.B = Eigen::MatrixXd::Zero(P, P);
  s.sum_sq = 0.02;
  s.points = 3;
  ParamVector u{};
  u[kCU] = 0.5;
  UncertaintyOptions o;
  const CovarianceEstimate without = CovarianceFromInformation(s, Flags({kF}), ParamVector{}, o);
  const CovarianceEstimate with = CovarianceFromInformation(s, Flags({kF}), ParamVector{}, o, u);
  ASSERT_TRUE(with.computed);
  ASSERT_EQ(with.stated.rows(), 1);
  // Rounding only: the numbers are small integers and their ratios.
  EXPECT_NEAR(with.stated_sensitivity(0, kCU), -2.0, 1e-12);
  EXPECT_NEAR(with.stated(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(with.independent(0, 0), without.independent(0, 0) + 1.0, 1e-12);
  EXPECT_NEAR(with.robot(0, 0), without.robot(0, 0) + 1.0, 1e-12);
  EXPECT_EQ(without.stated.size(), 0);
}

// The same on a random model of several free and fixed columns, against the least-squares
// refit of the data moved by a change dq of the fixed values: dp = S dq exactly (linear).
TEST(CovarianceTest, StatedSensitivityIsTheRefitsResponse) {
  const std::vector<int> free = {kF, kAlpha, kL, kXSZ};
  const LinearModel m = MakeModel(6, 20, {kF, kAlpha, kL, kXSZ, kCU, kCV}, 11);
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::VectorXd y(m.A.rows());
  for (int i = 0; i < y.size(); ++i) y[i] = n01(rng);
  ParamVector u{};
  u[kCU] = 1.0;
  u[kCV] = 0.3;
  InformationSums s = Sums(m, y, Eigen::VectorXd::Zero(6));
  const CovarianceEstimate c =
      CovarianceFromInformation(s, Flags(free), ParamVector{}, UncertaintyOptions(), u);
  ASSERT_EQ(c.stated_sensitivity.cols(), P + kNumPlateTolerances);
  Eigen::MatrixXd Af(m.A.rows(), free.size());
  for (size_t a = 0; a < free.size(); ++a) Af.col(a) = m.A.col(free[a]);
  for (int q : {kCU, kCV}) {
    // y = A_f p + A_q q: a change dq of the held value leaves y - A_q dq for p to fit.
    const Eigen::VectorXd p0 = Af.colPivHouseholderQr().solve(y);
    const Eigen::VectorXd p1 = Af.colPivHouseholderQr().solve(y - m.A.col(q) * 1.0);
    for (size_t a = 0; a < free.size(); ++a) {
      // Both solves are backward stable on a well-conditioned 120 x 4 system: 1e-9.
      EXPECT_NEAR(c.stated_sensitivity(a, q), p1[a] - p0[a], 1e-9) << ParamName(free[a]);
    }
  }
}

TEST(CovarianceTest, ClusteredErrorsMatchMonteCarlo) {
  const std::vector<int> free = {0, 3, 12, 20};
  const LinearModel m = MakeModel(15, 40, free, 3);
  const Eigen::VectorXd u = (Eigen::VectorXd(6) << 0.04, 0.04, 0.04, 0.01, 0.01, 0.01).finished();
  const double sigma = 0.05;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Refits fits = Refit(m.A, free, 2000, [&] {
    Eigen::VectorXd y(m.A.rows());
    for (int i = 0; i < y.size(); ++i) y[i] = sigma * n01(rng);
    for (size_t k = 0; k < m.Z.size(); ++k) {
      Eigen::VectorXd eta(6);
      for (int j = 0; j < 6; ++j) eta[j] = std::sqrt(u[j]) * n01(rng);
      y.segment(k * m.per_cluster, m.per_cluster) += m.Z[k] * eta;
    }
    return y;
  });
  UncertaintyOptions o;
  // The analytic estimate from one realization's residuals, as a calibration has it.
  const CovarianceEstimate c =
      CovarianceFromInformation(Sums(m, fits.first_r, u), Flags(free), Ones(), o);
  ASSERT_TRUE(c.computed);
  for (size_t a = 0; a < free.size(); ++a) {
    const double mc = fits.spread[a];
    EXPECT_NEAR(std::sqrt(c.robot(a, a)) / mc, 1.0, 0.06) << "parameter column " << free[a];
    EXPECT_LT(std::sqrt(c.independent(a, a)) / mc, 0.6) << "parameter column " << free[a];
  }
}

// Huber's pulled points (the header's H^+ O H^+): y = A x + eps, sigma 0.05, and every 10th
// row a gross outlier 50 sigma off with a random sign, fitted by Huber with c = 3 sigma
// (iteratively reweighted least squares here, independent of lpcal's solver). The estimate
// from one realization's fit (H over the rows with |r| <= c, O = c^2 sum over the others)
// matches the spread of 2000 re-drawn fits (6 %, as above), while without O it is far too
// small: each outlier pulls with c, as much noise again as the inliers' (measured: 0.97-1.01
// of the spread with O, 0.63-0.71 without).
TEST(CovarianceTest, HuberPulledPointsMatchMonteCarlo) {
  const std::vector<int> free = {0, 3, 12, 20};
  const LinearModel m = MakeModel(15, 40, free, 7);
  const int N = static_cast<int>(m.A.rows());
  Eigen::MatrixXd Af(N, free.size());
  for (size_t a = 0; a < free.size(); ++a) Af.col(a) = m.A.col(free[a]);
  const double sigma = 0.05, c = 3.0 * sigma;
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto huber_fit = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd x = Af.colPivHouseholderQr().solve(y);
    for (int it = 0; it < 200; ++it) {
      const Eigen::VectorXd r = y - Af * x;
      Eigen::VectorXd w(N);
      for (int i = 0; i < N; ++i) w[i] = std::abs(r[i]) <= c ? 1.0 : c / std::abs(r[i]);
      const Eigen::MatrixXd AtW = Af.transpose() * w.asDiagonal();
      const Eigen::VectorXd next = (AtW * Af).ldlt().solve(AtW * y);
      const double step = (next - x).norm();
      x = next;
      if (step < 1e-14) break;
    }
    return x;
  };
  const int draws = 2000;
  Eigen::MatrixXd xs(draws, free.size());
  Eigen::VectorXd first_r;
  for (int d = 0; d < draws; ++d) {
    Eigen::VectorXd y(N);
    for (int i = 0; i < N; ++i) {
      y[i] = sigma * n01(rng);
      if (i % 10 == 0) y[i] += (n01(rng) < 0.0 ? -50.0 : 50.0) * sigma;
    }
    const Eigen::VectorXd x = huber_fit(y);
    xs.row(d) = x.transpose();
    if (d == 0) first_r = y - Af * x;
  }
  InformationSums sums;
  sums.H = Eigen::MatrixXd::Zero(P, P);
  sums.B = Eigen::MatrixXd::Zero(P, P);
  sums.O = Eigen::MatrixXd::Zero(P, P);
  for (int i = 0; i < N; ++i) {
    const Eigen::VectorXd a = m.A.row(i).transpose();
    if (std::abs(first_r[i]) <= c) {
      sums.H += a * a.transpose();
      sums.sum_sq += first_r[i] * first_r[i];
      ++sums.points;
    } else {
      sums.O += c * c * a * a.transpose();
      ++sums.pulled;
    }
  }
  EXPECT_GE(sums.pulled, static_cast<size_t>(N / 10));  // the outliers, and a few tails
  UncertaintyOptions o;
  o.u_robot_mm = o.u_robot_deg = o.u_jitter_mm = 0.0;
  const CovarianceEstimate with = CovarianceFromInformation(sums, Flags(free), Ones(), o);
  InformationSums no_pull = sums;
  no_pull.O = Eigen::MatrixXd();
  no_pull.pulled = 0;
  const CovarianceEstimate without = CovarianceFromInformation(no_pull, Flags(free), Ones(), o);
  ASSERT_TRUE(with.computed && without.computed);
  EXPECT_EQ(with.points_pulled, sums.pulled);
  const Eigen::RowVectorXd mean = xs.colwise().mean();
  for (size_t a = 0; a < free.size(); ++a) {
    const double mc = std::sqrt((xs.col(a).array() - mean[a]).square().sum() / (draws - 1));
    EXPECT_NEAR(std::sqrt(with.independent(a, a)) / mc, 1.0, 0.06) << free[a];
    EXPECT_NEAR(std::sqrt(with.robot(a, a)) / mc, 1.0, 0.06) << free[a];
    EXPECT_LT(std::sqrt(without.independent(a, a)) / mc, 0.85) << free[a];
  }
}

// Detection noise whose size varies from point to point, var r_i = sigma_v^2 s_i^2, with s_i
// following one column of the design (in a calibration s_i is larger on the groove walls
// that some parameters rely on more): the robot estimate's sigma_v^2 H^+ H_s H^+ matches the
// spread of 2000 re-drawn fits (6 %, as above), where a common s^2 H^+ is measurably off
// (measured: 0.98-1.00 of the spread against 0.63-1.05).
TEST(CovarianceTest, HeteroscedasticDetectionMatchesMonteCarlo) {
  const std::vector<int> free = {0, 3, 12, 20};
  const LinearModel m = MakeModel(15, 40, free, 5);
  const int N = static_cast<int>(m.A.rows());
  Eigen::VectorXd s(N);
  const double amax = m.A.col(free[0]).cwiseAbs().maxCoeff();
  for (int i = 0; i < N; ++i) s[i] = 0.2 + 1.6 * std::abs(m.A(i, free[0])) / amax;
  const double sigma_v = 0.1;
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Refits fits = Refit(m.A, free, 2000, [&] {
    Eigen::VectorXd y(N);
    for (int i = 0; i < N; ++i) y[i] = s[i] * sigma_v * n01(rng);
    return y;
  });
  InformationSums sums = Sums(m, fits.first_r, Eigen::VectorXd::Zero(6));
  sums.Hs = m.A.transpose() * s.cwiseAbs2().asDiagonal() * m.A;
  sums.sum_s2 = s.squaredNorm();
  UncertaintyOptions o;
  o.u_robot_mm = o.u_robot_deg = o.u_jitter_mm = 0.0;
  const CovarianceEstimate c = CovarianceFromInformation(sums, Flags(free), Ones(), o);
  ASSERT_TRUE(c.computed);
  // sigma_v from one realization's residuals: 600 points give it to ~3 % (measured 0.991).
  EXPECT_NEAR(c.sigma_v_px / sigma_v, 1.0, 0.1);
  double worst_common = 0.0;
  for (size_t a = 0; a < free.size(); ++a) {
    const double mc = fits.spread[a];
    EXPECT_NEAR(std::sqrt(c.robot(a, a)) / mc, 1.0, 0.06) << "parameter column " << free[a];
    worst_common = std::max(worst_common, std::abs(std::sqrt(c.independent(a, a)) / mc - 1.0));
  }
  // The common-variance estimate is off by more than the 6 % tolerance somewhere, or this
  // case would not tell the two apart.
  EXPECT_GT(worst_common, 0.1);
}

// The same numbers as ceres::Covariance (DENSE_SVD) on a small calibration, where Ceres can
// still form the dense Jacobian.
TEST(CovarianceTest, MatchesCeresCovariance) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 6));
  CalibrationOptions o;
  o.lm.dev_every_iteration = false;
  o.lm.final_stage_gated = true;  // Ceres' covariance is that of the squares the gate accepts
  HoldFixedAtTruth(PaperTruth(), &o);
  const CalibrationResult r = Calibrate(sim.scans, o);
  ASSERT_TRUE(r.covariance.computed);
  const Observations obs = BuildObservations(sim.scans, o.clip, o.reduction);
  CalibrationOptions at = o;
  at.values = r.values;
  CalibrationProblem cp(obs, at);
  const PlateSurface surface(o.lm.blend_schedule_mm.back());
  // The final stage's problem at the solution: the detection form, its scales taken there,
  // handed to both (the calibration's own covariance takes the final stage's, from its start:
  // FinalStageRows; here both sides take the same ones).
  std::vector<double> scales = cp.Slopes(surface);
  for (double& s : scales) s = static_cast<float>(s);  // as FinalStageRows keeps them
  FinalStageRows rows;
  rows.scales.assign(scales.begin(), scales.end());
  const InformationSums sums =
      AccumulateInformation(obs, r.values, o.plate, surface, PointLoss::Gated(r.gate_mm),
                            ResidualForm::kDetection, o.uncertainty, 0, &rows);
  const CovarianceEstimate c =
      CovarianceFromInformation(sums, r.optimized, o.weight, o.uncertainty);
  ASSERT_TRUE(c.computed);
  std::unique_ptr<ceres::Problem> problem =
      cp.Build(surface, PointLoss::Gated(r.gate_mm), 1, false, ResidualForm::kDetection, false,
               std::move(scales));
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;  // every direction below min_reciprocal_condition_number dropped
  co.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance cov(co);
  const std::vector<const double*> blocks = {cp.intrinsics(), cp.hand_eye(), cp.plate()};
  ASSERT_TRUE(cov.Compute(blocks, problem.get()));
  Eigen::MatrixXd full(P, P);
  const int offsets[3] = {kIntrinsicOffset, kHandEyeOffset, kPlateOffset};
  const int sizes[3] = {kNumIntrinsics, kPoseSize, kPoseSize};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(sizes[a], sizes[b]);
      ASSERT_TRUE(cov.GetCovarianceBlock(blocks[a], blocks[b], m.data()));
      full.block(offsets[a], offsets[b], sizes[a], sizes[b]) = m;
    }
  }
  for (size_t a = 0; a < c.params.size(); ++a) {
    for (size_t b = 0; b < c.params.size(); ++b) {
      const double ceres_value = c.s2_mm2 * full(c.params[a], c.params[b]);
      const double scale = std::sqrt(c.independent(a, a) * c.independent(b, b));
      // Both are the same pseudo-inverse of J^T J; 1e-6 of the stds leaves room for Ceres'
      // SVD of the dense J against our SVD of J's triangular factor.
      EXPECT_NEAR(c.independent(a, b), ceres_value, 1e-6 * scale)
          << ParamName(c.params[a]) << ", " << ParamName(c.params[b]);
    }
  }
}

// The sums of AccumulateInformation (computed in the twist form, covariance.cc) against the
// header's per-point definitions, summed here from ProfileCost::Evaluate's full rows a_i and
// the lever built apart (SensorPointOf, base_from_sensor): per scan H, J^T eta, eta^T eta,
// sum s^2 a a^T, sum s^2 eta eta^T, J^T r, the jitter's sum_j (J^T G_j)(J^T G_j)^T, and
// Huber's pulled O. The lever is taken at the point the residual is evaluated at (the
// detection form's root v^_i). Height form with plain squares; detection form with a Huber c
// small enough that some points are pulled. Tolerance 1e-10 of sqrt(X_aa X_bb) per entry:
// two summation orders of ~10^3 terms, and a factor and its products between (the twist
// form's F' X) — measured 6.5e-14 at most (the jitter's sum; H 2.0e-14, E 2.4e-14); a wrong
// column or map moves an entry by its whole size.
TEST(CovarianceTest, TwistFormSumsEqualThePerPointDefinitions) {
  SimulationOptions so = SmallSimulation("detection-only", 4);
  const SimulationOutput sim = Simulate(so);
  const Observations obs = BuildObservations(sim.scans, {}, {});
  ParamVector x = so.truth;
  x[kXSZ] += 0.05;
  const double* params[3] = {x.data(), x.data() + kHandEyeOffset, x.data() + kPlateOffset};
  const PlateSurface surface(0.3);
  const PlateGeometry plate;
  UncertaintyOptions uo;
  for (const bool detection : {false, true}) {
    const ResidualForm form = detection ? ResidualForm::kDetection : ResidualForm::kHeight;
    const PointLoss loss = detection ? PointLoss::Huber(0.004) : PointLoss::Squared();
    const InformationSums sums = AccumulateInformation(obs, x, plate, surface, loss, form, uo, 1);
    const Rigid3<double> flange_from_sensor = RigidFromPose(params[1]);
    const SensorTrig<double> trig = SensorTrigOf(params[0]);
    size_t pulled = 0;
    Eigen::MatrixXd O = Eigen::MatrixXd::Zero(P, P);  // over every scan
    for (size_t scan = 0; scan < sums.scans.size(); ++scan) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P), Hs = H, Jit = H;
      Eigen::MatrixXd C = Eigen::MatrixXd::Zero(P, 6), E = Eigen::MatrixXd::Zero(6, 6), Es = E;
      Eigen::VectorXd Jr = Eigen::VectorXd::Zero(P);
      for (const ProfileObservation& po : obs.profiles) {
        if (po.scan != static_cast<int>(scan)) continue;
        const int n = static_cast<int>(po.end - po.begin);
        std::vector<double> s(n), roots(n), r(n), j0(n * kNumIntrinsics), j1(n * 6), j2(n * 6);
        std::unique_ptr<ProfileCost> probe(ProfileCost::Of(obs, po, plate, surface));
        probe->DetectionScales(params, s.data(), roots.data());
        std::unique_ptr<ProfileCost> cost(ProfileCost::Of(
            obs, po, plate, surface, PointLoss::Squared(), detection ? s.data() : nullptr));
        cost->DetectionScales(params, s.data());
        double* jac[3] = {j0.data(), j1.data(), j2.data()};
        ASSERT_TRUE(cost->Evaluate(params, r.data(), jac));
        const Rigid3<double> base_from_sensor = Compose(po.base_from_flange, flange_from_sensor);
        Eigen::MatrixXd JtG = Eigen::MatrixXd::Zero(P, 3);
        for (int i = 0; i < n; ++i) {
          Eigen::Matrix<double, P, 1> a;
          for (int c = 0; c < kNumIntrinsics; ++c) a[c] = j0[i * kNumIntrinsics + c];
          for (int c = 0; c < 6; ++c) {
            a[kHandEyeOffset + c] = j1[i * 6 + c];
            a[kPlateOffset + c] = j2[i * 6 + c];
          }
          const double c_i = loss.AtSlope(s[i]).scale;
          if (!std::isfinite(r[i])) continue;
          if (loss.kind == PointLoss::Kind::kHuber && std::abs(r[i]) > c_i) {
            O += c_i * c_i * a * a.transpose();
            ++pulled;
            continue;
          }
          const double v = detection && std::isfinite(roots[i]) ? roots[i] : obs.v[po.begin + i];
          double ps[3], lever[3];
          SensorPointOf(false, params[0], trig, static_cast<double>(obs.u[po.begin + i]), v, ps);
          for (int k = 0; k < 3; ++k) {
            lever[k] = base_from_sensor.R[3 * k] * ps[0] + base_from_sensor.R[3 * k + 1] * ps[1] +
                       base_from_sensor.R[3 * k + 2] * ps[2];
          }
          const Eigen::Vector3d g = -a.segment<3>(kPlateOffset);
          Eigen::Matrix<double, 6, 1> eta;
          eta << g, Eigen::Vector3d(lever[0], lever[1], lever[2]).cross(g);
          const double w2 = std::isfinite(s[i]) ? s[i] * s[i] : 0.0;
          H += a * a.transpose();
          Hs += w2 * a * a.transpose();
          C += a * eta.transpose();
          E += eta * eta.transpose();
          Es += w2 * eta * eta.transpose();
          Jr += a * r[i];
          JtG += a * g.transpose();
        }
        Jit += JtG * JtG.transpose();
      }
      const ScanInformation& si = sums.scans[scan];
      auto expect = [&](const Eigen::MatrixXd& got, const Eigen::MatrixXd& want, const char* what) {
        ASSERT_EQ(got.rows(), want.rows());
        ASSERT_EQ(got.cols(), want.rows());  // square: H, Hs, E, Es, Jit
        double worst = 0.0;
        for (Eigen::Index i = 0; i < want.rows(); ++i) {
          for (Eigen::Index j = 0; j < want.cols(); ++j) {
            const double scale = std::sqrt(std::abs(want(i, i)) * std::abs(want(j, j)));
            const double tol = 1e-10 * scale + 1e-300;
            worst = std::max(worst, std::abs(got(i, j) - want(i, j)) / tol);
          }
        }
        EXPECT_LE(worst, 1.0) << what << (detection ? " detection" : " height") << " scan " << scan;
      };
      expect(si.H, H, "H");
      expect(si.Hs, Hs, "Hs");
      expect(si.E, E, "E");
      expect(si.Es, Es, "Es");
      expect(si.Jit, Jit, "Jit");
      // J^T eta and J^T r against sqrt(H_aa E_bb), sqrt(H_aa sum r^2).
      for (int a = 0; a < P; ++a) {
        for (int b = 0; b < 6; ++b) {
          EXPECT_LE(std::abs(si.C(a, b) - C(a, b)), 1e-10 * std::sqrt(H(a, a) * E(b, b)) + 1e-300)
              << ParamName(a) << " eta " << b;
        }
        EXPECT_LE(std::abs(si.Jr[a] - Jr[a]), 1e-10 * std::sqrt(H(a, a) * si.sum_sq) + 1e-300)
            << ParamName(a);
      }
    }
    EXPECT_EQ(sums.pulled, pulled);
    for (int a = 0; a < P; ++a) {
      for (int b = 0; b < P; ++b) {
        EXPECT_LE(std::abs(sums.O(a, b) - O(a, b)), 1e-10 * std::sqrt(O(a, a) * O(b, b)) + 1e-300)
            << ParamName(a) << ", " << ParamName(b);
      }
    }
    if (detection) {
      EXPECT_GT(pulled, 0u);  // Huber's c of 4 um pulls some points
    }
  }
}

// theta turns {S} about Z_S exactly as the hand-eye rotation can: with both free the
// analysis names a null direction through theta and recommends fixing theta.
// The intrinsics a calibration holds (and states no u for) left out of the sums
// (AccumulateInformation's `wanted`, what Calibrate passes): the kept rows and columns of H,
// B, H_s and J^T r are those of the sums over every column, the left-out ones zero, and the
// covariance of the free parameters the same.
TEST(CovarianceTest, HeldIntrinsicsLeftOutChangeNothingKept) {
  const SimulationOptions so = SmallSimulation("paper", 4);
  const SimulationOutput sim = Simulate(so);
  const Observations obs = BuildObservations(sim.scans, {}, {});
  const CalibrationOptions options;  // f, alpha, L, k1, p1, p2 and both poses free
  const PlateSurface surface(0.005);
  const PointLoss loss = PointLoss::Huber(0.004);
  const InformationSums all =
      AccumulateInformation(obs, so.truth, options.plate, surface, loss, ResidualForm::kDetection,
                            options.uncertainty, 2);
  const InformationSums kept =
      AccumulateInformation(obs, so.truth, options.plate, surface, loss, ResidualForm::kDetection,
                            options.uncertainty, 2, nullptr, &options.optimize);
  ASSERT_GT(kept.pulled, 0u);  // the pulled points' sums O are compared too
  const double h_max = all.H.cwiseAbs().maxCoeff(), b_max = all.B.cwiseAbs().maxCoeff();
  int held = 0;
  for (int a = 0; a < P; ++a) {
    const bool camera = a >= kIntrinsicOffset && a < kIntrinsicOffset + kNumCameraIntrinsics;
    if (camera && !options.optimize[a]) {
      ++held;
      EXPECT_EQ(kept.H.row(a).cwiseAbs().maxCoeff(), 0.0) << a;
      EXPECT_EQ(kept.B.row(a).cwiseAbs().maxCoeff(), 0.0) << a;
      continue;
    }
    if (!camera && a < kIntrinsicOffset + kNumIntrinsics) continue;  // sx, sz: never filled
    for (int b = 0; b < P; ++b) {
      const bool b_camera = b >= kIntrinsicOffset && b < kIntrinsicOffset + kNumCameraIntrinsics;
      if (b < kIntrinsicOffset + kNumIntrinsics && !(b_camera && options.optimize[b])) continue;
      // The same sums in another order of the QR's columns: rounding only (measured 4e-21
      // of the largest entry; 1e-9 is still far below any column a mapping error would move).
      EXPECT_NEAR(kept.H(a, b), all.H(a, b), 1e-9 * h_max) << a << ", " << b;
      EXPECT_NEAR(kept.B(a, b), all.B(a, b), 1e-9 * b_max) << a << ", " << b;
      EXPECT_NEAR(kept.Hs(a, b), all.Hs(a, b), 1e-9 * all.Hs.cwiseAbs().maxCoeff()) << a;
      EXPECT_NEAR(kept.O(a, b), all.O(a, b), 1e-9 * all.O.cwiseAbs().maxCoeff()) << a;
    }
    EXPECT_NEAR(kept.Jr[a], all.Jr[a], 1e-9 * all.Jr.cwiseAbs().maxCoeff()) << a;
  }
  EXPECT_EQ(held, 6);  // cU, cV, theta, k2, dU, dV
  const CovarianceEstimate ca =
      CovarianceFromInformation(all, options.optimize, options.weight, options.uncertainty);
  const CovarianceEstimate ck =
      CovarianceFromInformation(kept, options.optimize, options.weight, options.uncertainty);
  ASSERT_TRUE(ca.computed && ck.computed);
  for (int i : ca.params) {
    // Measured 4.7e-13 (the normalized J's singular values span 67, its H's 4,500): 1e-5
    // bounds H's 1e-9 above through that condition number with room.
    EXPECT_NEAR(ck.Std(i), ca.Std(i), 1e-5 * ca.Std(i)) << ParamName(i);
  }
}

TEST(IdentifiabilityTest, ThetaWithHandEyeRotationIsNamed) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 8));
  CalibrationOptions o;
  HoldFixedAtTruth(PaperTruth(), &o);
  o.optimize[kTheta] = true;
  o.lm.dev_every_iteration = false;
  o.lm.max_iterations_per_stage = 20;
  o.lm.gauge_threshold = 0.0;  // theta left free by the solve: the covariance must find it
  const CalibrationResult r = Calibrate(sim.scans, o);
  const Identifiability& id = r.identifiability;
  ASSERT_TRUE(id.computed);
  ASSERT_FALSE(id.weak.empty());
  const WeakDirection& d = id.weak.front();
  std::printf("theta's direction: relative singular value %.3e\n", d.relative);
  EXPECT_TRUE(d.null) << d.relative;
  // Found far below svd_threshold (1e-8), not at the rounding floor of J^T J (~1e-8, where
  // the eigenvalues of J^T J put it at 1.1e-8 on one machine and 0 on another): the QR of J
  // resolves it to ~2.5e-16 (measured); 1e-12 keeps four orders of margin to the threshold
  // and more than three to the measured value.
  EXPECT_LT(d.relative, 1e-12);
  bool has_theta = false;
  for (const auto& [param, v] : d.components) has_theta |= param == kTheta;
  EXPECT_TRUE(has_theta);
  EXPECT_EQ(d.recommend_fix, kTheta);
  ASSERT_FALSE(id.recommend_fix.empty());
  EXPECT_EQ(id.recommend_fix.front(), kTheta);
  // The rank drops by one and theta's direction is out of the covariance; theta has no std
  // (not a misleadingly small one), nor the hand-eye rotations that share the direction.
  EXPECT_EQ(r.covariance.rank, static_cast<int>(r.covariance.params.size()) - 1);
  EXPECT_TRUE(std::isnan(r.covariance.Std(kTheta)));
  for (const auto& [param, v] : d.components) EXPECT_TRUE(std::isnan(r.covariance.Std(param)));
  EXPECT_FALSE(std::isnan(r.covariance.Std(kF)));
}

// The paper's set (theta, cU, cV, k2, dU, dV fixed): no weak direction.
TEST(IdentifiabilityTest, PaperSetHasNoWeakDirection) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 8));
  CalibrationOptions o;
  HoldFixedAtTruth(PaperTruth(), &o);
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = Calibrate(sim.scans, o);
  ASSERT_TRUE(r.identifiability.computed);
  EXPECT_TRUE(r.identifiability.weak.empty());
  EXPECT_EQ(r.covariance.rank, static_cast<int>(r.covariance.params.size()));
}

}  // namespace
}  // namespace lpcal
