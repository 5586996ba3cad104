// lpcal verify's statistics (solver/verify.h): the chi-square tails against closed forms and
// tables, the residual test's distribution against its closed-form mean and a Monte Carlo of
// the linear model it describes, and decisions on simulated cells: the same cell, the plate
// moved, the hand-eye moved.
#include "solver/verify.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "small_simulation.h"
#include "solver/calibrate.h"

namespace lpcal {
namespace {

// The series and the continued fraction stop at 1e-16 to 1e-17 relative; 1e-12 leaves room
// for lgamma and exp (k = 1: erfc's own accuracy and lgamma(1/2), 1e-10).
TEST(VerifyTest, ChiSquareTailsMatchClosedFormsAndTables) {
  for (double x : {0.1, 1.0, 3.0, 10.0, 40.0}) {
    // k = 2: exp(-x/2); k = 6: exp(-x/2)(1 + x/2 + x^2/8); k = 1: erfc(sqrt(x/2)).
    EXPECT_NEAR(ChiSquareUpperTail(x, 2), std::exp(-x / 2), 1e-13 + 1e-12 * std::exp(-x / 2));
    const double h = x / 2;
    const double q6 = std::exp(-h) * (1 + h + h * h / 2);
    EXPECT_NEAR(ChiSquareUpperTail(x, 6), q6, 1e-13 + 1e-12 * q6);
    const double q1 = std::erfc(std::sqrt(h));
    EXPECT_NEAR(ChiSquareUpperTail(x, 1), q1, 1e-13 + 1e-10 * q1);
  }
  // Table values (Abramowitz & Stegun 26.8), printed to 3 decimals.
  EXPECT_NEAR(ChiSquareQuantile(0.99, 12), 26.217, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.995, 6), 18.548, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 30), 50.892, 1e-3);
}

// sum of 10 unit lambdas: chi^2_10 exactly. The 0.99-quantile of 100,000 draws errs by
// sqrt(p (1 - p) / n) / f(q) = 3.1e-4 / 0.0035 = 0.09 (f the chi^2_10 density at 23.2):
// 0.4 is over 4 of those.
TEST(VerifyTest, DrawsOfAChiSquareSum) {
  ResidualDistribution d;
  d.lambda = Eigen::VectorXd::Ones(10);
  const std::vector<double> draws = DrawSorted(d, 100000, 7);
  EXPECT_NEAR(Quantile(draws, 0.99), ChiSquareQuantile(0.99, 10), 0.4);
  EXPECT_NEAR(UpperTail(draws, ChiSquareQuantile(0.9, 10)), 0.1, 0.004);  // 4 x sqrt(.09/1e5)
  // The same seed, the same draws.
  EXPECT_EQ(DrawSorted(d, 1000, 3), DrawSorted(d, 1000, 3));
}

// A linear model of exactly the residual test's kind: 3 scans of 60 points, the plate q and
// three held parameters c, each point's row of J, its robot lever eta_i and scale s_i drawn
// once. The sums are built from those rows by hand; x = e + J_eta eta + J_c dc drawn 40,000
// times, q fitted by least squares, T = |r|^2.
struct LinearCell {
  static constexpr int kScans = 3, kPerScan = 60;
  std::vector<int> held = {0, kHandEyeOffset, kHandEyeOffset + 4};
  Eigen::MatrixXd J, Jeta;  // N x kNumParams; N x 6 (each point's own scan's eta)
  Eigen::VectorXd s;
  Eigen::MatrixXd Cc;
  UncertaintyOptions u;
  double sigma_v = 0.1;
  InformationSums sums;

  LinearCell() {
    const int N = kScans * kPerScan;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.3, 0.8);
    J = Eigen::MatrixXd::Zero(N, kNumParams);
    Jeta = Eigen::MatrixXd::Zero(N, 6);
    s.resize(N);
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k < kPoseSize; ++k) J(i, kPlateOffset + k) = n(rng);
      for (int c : held) J(i, c) = n(rng);
      for (int k = 0; k < 3; ++k) Jeta(i, k) = n(rng);
      for (int k = 3; k < 6; ++k) Jeta(i, k) = 100.0 * n(rng);  // a lever of ~100 mm
      s[i] = uni(rng);
    }
    Eigen::MatrixXd A(3, 3);
    for (int a = 0; a < 9; ++a) A(a / 3, a % 3) = 0.02 * n(rng);
    Cc = A * A.transpose();
    u.u_robot_mm = 0.01;
    u.u_robot_deg = 0.005;
    u.u_jitter_mm = 0.0;
    const double ur = u.u_robot_deg * kDegToRad;
    Eigen::Matrix<double, 6, 1> ud;
    ud << 1e-4, 1e-4, 1e-4, ur * ur, ur * ur, ur * ur;
    const int P = kNumParams;
    sums.H = J.transpose() * J;
    sums.Hs = J.transpose() * s.cwiseAbs2().asDiagonal() * J;
    sums.B = Eigen::MatrixXd::Zero(P, P);
    sums.sum_s2 = s.squaredNorm();
    sums.points = N;
    for (int k = 0; k < kScans; ++k) {
      const Eigen::MatrixXd Jk = J.middleRows(k * kPerScan, kPerScan);
      const Eigen::MatrixXd Ek = Jeta.middleRows(k * kPerScan, kPerScan);
      const Eigen::VectorXd sk = s.segment(k * kPerScan, kPerScan);
      ScanInformation si;
      si.points = kPerScan;
      si.sum_s2 = sk.squaredNorm();
      si.sum_s4 = sk.cwiseAbs2().squaredNorm();
      si.H = Jk.transpose() * Jk;
      si.Hs = Jk.transpose() * sk.cwiseAbs2().asDiagonal() * Jk;
      si.Jit = Eigen::MatrixXd::Zero(P, P);
      si.C = Jk.transpose() * Ek;
      si.E = Ek.transpose() * Ek;
      si.Es = Ek.transpose() * sk.cwiseAbs2().asDiagonal() * Ek;
      sums.B += si.C * ud.asDiagonal() * si.C.transpose();
      sums.trace_robot += (ud.asDiagonal() * si.E).trace();
      sums.scans.push_back(si);
    }
  }
};

TEST(VerifyTest, ResidualDistributionMeanIsTheClosedForm) {
  const LinearCell cell;
  const ConsistencyModel m =
      BuildConsistencyModel(cell.sums, cell.held, cell.Cc, cell.sigma_v, cell.u);
  // tr(A Sigma) = sigma^2 (sum s^2 - tr(H^-1 H_s,qq)) + tr(U J_eta^T J_eta) - tr(H^-1 B_qq)
  //             + tr(C_c (H_cc - H_cq H^-1 H_qc))
  const Eigen::MatrixXd& H = cell.sums.H;
  const Eigen::MatrixXd Hqq = H.block(kPlateOffset, kPlateOffset, 6, 6);
  const Eigen::MatrixXd Hinv = Hqq.inverse();
  Eigen::MatrixXd Hqc(6, 3), Hcc(3, 3);
  for (int b = 0; b < 3; ++b) {
    Hqc.col(b) = H.block(kPlateOffset, cell.held[b], 6, 1);
    for (int a = 0; a < 3; ++a) Hcc(a, b) = H(cell.held[a], cell.held[b]);
  }
  const double s2 = cell.sigma_v * cell.sigma_v;
  const double closed =
      s2 * (cell.sums.sum_s2 -
            (Hinv * cell.sums.Hs.block(kPlateOffset, kPlateOffset, 6, 6)).trace()) +
      cell.sums.trace_robot - (Hinv * cell.sums.B.block(kPlateOffset, kPlateOffset, 6, 6)).trace() +
      (cell.Cc * (Hcc - Hqc.transpose() * Hinv * Hqc)).trace();
  EXPECT_NEAR(m.total.Mean(), closed, 1e-9 * closed);
  // The scans' shares add up to the whole.
  double sum = 0.0;
  for (const ResidualDistribution& d : m.per_scan) sum += d.Mean();
  EXPECT_NEAR(sum, closed, 1e-9 * closed);
}

TEST(VerifyTest, ResidualDistributionMatchesAMonteCarlo) {
  const LinearCell cell;
  const ConsistencyModel m =
      BuildConsistencyModel(cell.sums, cell.held, cell.Cc, cell.sigma_v, cell.u);
  const int N = static_cast<int>(cell.J.rows());
  Eigen::MatrixXd Jq = cell.J.middleCols(kPlateOffset, 6);
  const Eigen::MatrixXd Q = Jq * (Jq.transpose() * Jq).inverse() * Jq.transpose();
  const Eigen::MatrixXd Aproj = Eigen::MatrixXd::Identity(N, N) - Q;
  Eigen::MatrixXd Jc(N, 3);
  for (int b = 0; b < 3; ++b) Jc.col(b) = cell.J.col(cell.held[b]);
  const Eigen::MatrixXd Lc = cell.Cc.llt().matrixL();
  const double ur = cell.u.u_robot_deg * kDegToRad;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const int runs = 40000;
  std::vector<double> T(runs), Tk0(runs);
  for (int r = 0; r < runs; ++r) {
    Eigen::VectorXd x(N);
    for (int i = 0; i < N; ++i) x[i] = cell.sigma_v * cell.s[i] * n(rng);
    for (int k = 0; k < LinearCell::kScans; ++k) {
      Eigen::Matrix<double, 6, 1> eta;
      for (int a = 0; a < 3; ++a) eta[a] = cell.u.u_robot_mm * n(rng);
      for (int a = 3; a < 6; ++a) eta[a] = ur * n(rng);
      x.segment(k * LinearCell::kPerScan, LinearCell::kPerScan) +=
          cell.Jeta.middleRows(k * LinearCell::kPerScan, LinearCell::kPerScan) * eta;
    }
    Eigen::Vector3d z(n(rng), n(rng), n(rng));
    x += Jc * (Lc * z);
    const Eigen::VectorXd res = Aproj * x;
    T[r] = res.squaredNorm();
    Tk0[r] = res.head(LinearCell::kPerScan).squaredNorm();
  }
  // Moments of the draws and the standard errors of the Monte Carlo's own estimates:
  // sd / sqrt(n) for a mean, sqrt((m4 - var^2) / n) for a variance, and for the
  // 0.99-quantile the half-width of the order statistics n (p +- sqrt(p (1 - p) / n)).
  auto moments = [&](const std::vector<double>& x, double* mean, double* var, double* m4) {
    *mean = *var = *m4 = 0.0;
    for (double t : x) *mean += t / runs;
    for (double t : x) {
      const double d = t - *mean;
      *var += d * d / (runs - 1);
      *m4 += d * d * d * d / runs;
    }
  };
  double mean, var, m4, mean0, var0, m40;
  moments(T, &mean, &var, &m4);
  moments(Tk0, &mean0, &var0, &m40);
  auto quantile_se = [](const std::vector<double>& sorted, double p) {
    const double h = std::sqrt(p * (1.0 - p) / static_cast<double>(sorted.size()));
    return 0.5 * (Quantile(sorted, p + h) - Quantile(sorted, p - h));
  };
  const double se_mean = std::sqrt(var / runs), se_mean0 = std::sqrt(var0 / runs);
  const double se_var = std::sqrt((m4 - var * var) / runs);
  // Each within 4 of its standard errors.
  EXPECT_NEAR(m.total.Mean(), mean, 4.0 * se_mean);
  EXPECT_NEAR(m.per_scan[0].Mean(), mean0, 4.0 * se_mean0);  // scan 0's share
  // The variance without the model tolerance (which the Monte Carlo has not).
  const Eigen::MatrixXd Hinv = cell.sums.H.block(kPlateOffset, kPlateOffset, 6, 6).inverse();
  const double noise_mean =
      cell.sigma_v * cell.sigma_v *
      (cell.sums.sum_s2 - (Hinv * cell.sums.Hs.block(kPlateOffset, kPlateOffset, 6, 6)).trace());
  ResidualDistribution exact = m.total;
  exact.gaussian_var -= std::pow(kNoiseModelTolerance * noise_mean, 2);
  EXPECT_NEAR(exact.Variance(), var, 4.0 * se_var);
  std::sort(T.begin(), T.end());
  const std::vector<double> model_draws = DrawSorted(exact, 100000, 1);
  const double q_mc = Quantile(T, 0.99), q_model = Quantile(model_draws, 0.99);
  const double se_q = std::hypot(quantile_se(T, 0.99), quantile_se(model_draws, 0.99));
  std::printf(
      "T: mean %.6g (model %.6g, se %.2g), scan 0 %.6g (model %.6g, se %.2g), variance %.6g "
      "(model %.6g, se %.2g), 0.99-quantile %.6g (model %.6g, se %.2g); robot and calibration "
      "%.0f %% of the mean\n",
      mean, exact.Mean(), se_mean, mean0, m.per_scan[0].Mean(), se_mean0, var, exact.Variance(),
      se_var, q_mc, q_model, se_q, 100.0 * exact.lambda.sum() / mean);
  EXPECT_NEAR(q_model, q_mc, 4.0 * se_q);
}

// Detection-only scans of the paper plan at 20 profiles a scan: calibrated from seed 1, then
// verified with fresh scans.
class VerifyCellTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimulationOptions so = SmallSimulation("detection-only", 20);
    so.seed = 1;
    truth_ = new ParamVector(so.truth);
    CalibrationOptions o;
    HoldFixedAtTruth(so.truth, &o);
    o.lm.dev_every_iteration = false;
    // The robot's accuracy as the simulation has it (none), as lpcal simulate's configuration
    // states it.
    o.uncertainty.u_robot_mm = so.robot_translation_mm;
    o.uncertainty.u_robot_deg = so.robot_rotation_deg;
    o.uncertainty.u_jitter_mm = so.robot_jitter_mm;
    const CalibrationResult r = Calibrate(Simulate(so).scans, o);
    ASSERT_TRUE(r.converged);
    options_ = new CalibrationOptions(o);
    options_->values = r.values;
    covariance_ = new ParameterCovariance;
    covariance_->params = r.covariance.params;
    covariance_->matrix = r.covariance.Chosen();
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete options_;
    delete covariance_;
  }
  static VerifyResult Verify(int seed, const ParamVector& truth, bool plate_unmoved) {
    SimulationOptions so = SmallSimulation("detection-only", 20);
    so.seed = seed;
    so.truth = truth;
    VerifyOptions vo;
    vo.plate_unmoved = plate_unmoved;
    vo.draws = 20000;
    return VerifyCalibration(Simulate(so).scans, *options_, *covariance_, 0.0, vo);
  }
  static ParamVector* truth_;
  static CalibrationOptions* options_;
  static ParameterCovariance* covariance_;
};
ParamVector* VerifyCellTest::truth_ = nullptr;
CalibrationOptions* VerifyCellTest::options_ = nullptr;
ParameterCovariance* VerifyCellTest::covariance_ = nullptr;

TEST_F(VerifyCellTest, TheSameCellHolds) {
  const VerifyResult v = Verify(2, *truth_, true);
  ASSERT_TRUE(v.computed);
  for (const std::string& r : v.reasons) std::printf("%s\n", r.c_str());
  EXPECT_TRUE(v.holds);
  EXPECT_EQ(v.cause, LikelyCause::kNone);
  EXPECT_EQ(v.parameters.dof, 12);
  EXPECT_TRUE(v.plate_tested);
  EXPECT_EQ(v.scans.size(), 15u);
}

TEST_F(VerifyCellTest, AMovedPlateHoldsUnlessStatedUnmoved) {
  ParamVector t = *truth_;
  t[kPlateOffset] += 5.0;
  t[kPlateOffset + 5] += 2.0;
  const VerifyResult free_plate = Verify(3, t, false);
  ASSERT_TRUE(free_plate.computed);
  EXPECT_TRUE(free_plate.holds);
  std::printf("plate X_BR shift %.5f mm, its std %.5f mm\n", free_plate.plate_shift[0],
              free_plate.plate_shift_std[0]);
  // Measured 4.99943 mm with a std of 0.00057 mm; 0.05 mm is far above that and far below the
  // groove pitch (a located plate a whole pitch off would fail it).
  EXPECT_NEAR(free_plate.plate_shift[0], 5.0, 0.05);
  const VerifyResult unmoved = Verify(3, t, true);
  EXPECT_FALSE(unmoved.holds);
  EXPECT_EQ(unmoved.cause, LikelyCause::kPlate);
}

TEST_F(VerifyCellTest, AMovedHandEyeFailsAndIsNamed) {
  for (const auto& [param, delta] : {std::pair{kHandEyeOffset, 1.0},         // X_SZ + 1 mm
                                     std::pair{kHandEyeOffset + 3, 0.1}}) {  // RX_SZ + 0.1 deg
    ParamVector t = *truth_;
    t[param] += delta;
    const VerifyResult v = Verify(4, t, false);
    ASSERT_TRUE(v.computed);
    for (const std::string& r : v.reasons) std::printf("%s\n", r.c_str());
    EXPECT_FALSE(v.holds) << ParamName(param);
    EXPECT_EQ(v.cause, LikelyCause::kHandEye) << ParamName(param);
    // The one-step estimate of the change, within 5 %: measured X_SZ 0.99737 mm (std 0.0023)
    // and RX_SZ 0.10111 deg (std 0.0012), so 5 % is 4 std of RX_SZ's step and 22 of X_SZ's.
    std::printf("%s: pulled %.5g, std %.3g\n", ParamName(param), v.parameter_shift[param],
                v.parameter_shift_std[param]);
    EXPECT_NEAR(v.parameter_shift[param], delta, 0.05 * delta) << ParamName(param);
  }
}

}  // namespace
}  // namespace lpcal
