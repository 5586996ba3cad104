#include "solver/verify.h"

#include <glog/logging.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "solver/calibrate.h"
#include "solver/data_checks.h"
#include "solver/observations.h"

namespace lpcal {

namespace {

using Eigen::MatrixXd;

std::vector<int> PlateIndices() {
  std::vector<int> q(kPoseSize);
  for (int k = 0; k < kPoseSize; ++k) q[k] = kPlateOffset + k;
  return q;
}

MatrixXd Sub(const MatrixXd& m, const std::vector<int>& rows, const std::vector<int>& cols) {
  MatrixXd out(rows.size(), cols.size());
  for (size_t a = 0; a < rows.size(); ++a) {
    for (size_t b = 0; b < cols.size(); ++b) out(a, b) = m(rows[a], cols[b]);
  }
  return out;
}

// The symmetric square root of a covariance (negative eigenvalues, rounding, clipped).
MatrixXd SymmetricRoot(const MatrixXd& c) {
  if (c.size() == 0) return c;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (c + c.transpose()));
  CHECK_EQ(eig.info(), Eigen::Success);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         eig.eigenvectors().transpose();
}

Eigen::VectorXd Eigenvalues(const MatrixXd& m) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (m + m.transpose()),
                                                    Eigen::EigenvaluesOnly);
  CHECK_EQ(eig.info(), Eigen::Success);
  return eig.eigenvalues().cwiseMax(0.0);
}

double Square(double x) { return x * x; }

std::string Fixed(double x, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << x;
  return s.str();
}

std::string General(double x, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

}  // namespace

std::string VerifyOptions::Check() const {
  std::string e;
  if (!(false_alarm > 0.0 && false_alarm < 0.5)) e += "false_alarm must lie in (0, 0.5); ";
  if (draws < 1000) e += "draws must be at least 1000; ";
  if (!e.empty()) e.resize(e.size() - 2);
  return e;
}

std::vector<double> DrawSorted(const ResidualDistribution& d, int draws, uint64_t seed) {
  std::vector<double> lambda;
  const double top = d.lambda.size() > 0 ? d.lambda.maxCoeff() : 0.0;
  for (int i = 0; i < d.lambda.size(); ++i) {
    if (d.lambda[i] > 1e-12 * top) lambda.push_back(d.lambda[i]);
  }
  const double sd = std::sqrt(std::max(0.0, d.gaussian_var));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> out(static_cast<size_t>(draws));
  for (double& x : out) {
    x = d.gaussian_mean + sd * normal(rng);
    for (double l : lambda) {
      const double z = normal(rng);
      x += l * z * z;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

double UpperTail(const std::vector<double>& sorted, double x) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), x);
  return static_cast<double>(sorted.end() - it) / static_cast<double>(sorted.size());
}

double Quantile(const std::vector<double>& sorted, double p) {
  CHECK(!sorted.empty());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

double ChiSquareUpperTail(double x, int k) {
  CHECK_GE(k, 1);
  if (!(x > 0.0)) return 1.0;
  const double a = 0.5 * k, h = 0.5 * x;
  const double log_prefix = a * std::log(h) - h - std::lgamma(a);
  if (h < a + 1.0) {  // P(a, h) by its series, Q = 1 - P
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= h / (a + n);
      sum += term;
      if (std::abs(term) < 1e-17 * std::abs(sum)) break;
    }
    return std::clamp(1.0 - std::exp(log_prefix) * sum, 0.0, 1.0);
  }
  // Q(a, h) by the continued fraction (modified Lentz).
  const double tiny = 1e-300;
  double b = h + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, f = d;
  for (int n = 1; n < 10000; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    f *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::clamp(std::exp(log_prefix) * f, 0.0, 1.0);
}

double ChiSquareQuantile(double p, int k) {
  CHECK(p > 0.0 && p < 1.0);
  double lo = 0.0, hi = std::max(1.0, 2.0 * k);
  while (ChiSquareUpperTail(hi, k) > 1.0 - p) hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareUpperTail(mid, k) > 1.0 - p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ConsistencyModel BuildConsistencyModel(const InformationSums& sums, const std::vector<int>& held,
                                       const MatrixXd& held_covariance, double sigma_v_px,
                                       const UncertaintyOptions& robot) {
  const int K = static_cast<int>(sums.scans.size());
  const int m = static_cast<int>(held.size());
  CHECK_EQ(held_covariance.rows(), m);
  const int D = 6 * K + m;
  const std::vector<int> q = PlateIndices();
  const MatrixXd Hqq = Sub(sums.H, q, q);
  const MatrixXd Hinv = Hqq.ldlt().solve(MatrixXd::Identity(kPoseSize, kPoseSize));
  const double s2 = sigma_v_px * sigma_v_px;
  const double uj2 = robot.u_jitter_mm * robot.u_jitter_mm;
  const double ur = robot.u_robot_deg * kDegToRad;
  // W: the root of diag(U, .., U, C_c).
  MatrixXd W = MatrixXd::Zero(D, D);
  for (int k = 0; k < K; ++k) {
    for (int a = 0; a < 3; ++a) {
      W(6 * k + a, 6 * k + a) = robot.u_robot_mm;
      W(6 * k + 3 + a, 6 * k + 3 + a) = ur;
    }
  }
  if (m > 0) W.block(6 * K, 6 * K, m, m) = SymmetricRoot(held_covariance);
  // J_q^T G over every scan.
  MatrixXd JqG = MatrixXd::Zero(kPoseSize, D);
  for (int k = 0; k < K; ++k) {
    JqG.block(0, 6 * k, kPoseSize, 6) = sums.scans[k].C.middleRows(kPlateOffset, kPoseSize);
  }
  if (m > 0) JqG.rightCols(m) = Sub(sums.H, q, held);
  const MatrixXd HinvJqG = Hinv * JqG;
  const MatrixXd Hs_qq = Sub(sums.Hs, q, q);
  MatrixXd Jit_qq = MatrixXd::Zero(kPoseSize, kPoseSize);
  for (const ScanInformation& s : sums.scans) Jit_qq += Sub(s.Jit, q, q);

  ConsistencyModel out;
  double noise_total = 0.0;
  MatrixXd N_total = MatrixXd::Zero(D, D);
  for (int k = 0; k < K; ++k) {
    const ScanInformation& s = sums.scans[k];
    // G^T P_k G and J_q,k^T G: scan k's rows only touch eta_k and dc.
    MatrixXd GPG = MatrixXd::Zero(D, D);
    GPG.block(6 * k, 6 * k, 6, 6) = s.E;
    MatrixXd JqkG = MatrixXd::Zero(kPoseSize, D);
    JqkG.block(0, 6 * k, kPoseSize, 6) = s.C.middleRows(kPlateOffset, kPoseSize);
    MatrixXd Ms = MatrixXd::Zero(D, D);
    Ms.block(6 * k, 6 * k, 6, 6) = s.Es;
    if (m > 0) {
      const MatrixXd Cc = Sub(s.C, held, {0, 1, 2, 3, 4, 5});  // J_c^T J_eta,k (m x 6)
      GPG.block(6 * k, 6 * K, 6, m) = Cc.transpose();
      GPG.block(6 * K, 6 * k, m, 6) = Cc;
      GPG.block(6 * K, 6 * K, m, m) = Sub(s.H, held, held);
      JqkG.rightCols(m) = Sub(s.H, q, held);
      Ms.block(6 * K, 6 * K, m, m) = Sub(s.Hs, held, held);
    }
    const MatrixXd Hk_qq = Sub(s.H, q, q);
    // N_k = G^T A P_k A G with A = I - J_q H^-1 J_q^T.
    const MatrixXd Nk = GPG - JqkG.transpose() * HinvJqG - HinvJqG.transpose() * JqkG +
                        HinvJqG.transpose() * Hk_qq * HinvJqG;
    N_total += Nk;
    ResidualDistribution d;
    const double noise_mean = s2 * (s.sum_s2 - 2.0 * (Hinv * Sub(s.Hs, q, q)).trace() +
                                    (Hinv * Hs_qq * Hinv * Hk_qq).trace());
    const double jitter_mean = uj2 * (s.g2 - 2.0 * (Hinv * Sub(s.Jit, q, q)).trace() +
                                      (Hinv * Jit_qq * Hinv * Hk_qq).trace());
    d.gaussian_mean = noise_mean + jitter_mean;
    d.gaussian_var = 2.0 * s2 * s2 * s.sum_s4 + 2.0 * uj2 * uj2 * s.jitter4 +
                     4.0 * s2 * (W * Ms * W).trace() + Square(kNoiseModelTolerance * noise_mean);
    d.lambda = Eigenvalues(W * Nk * W);
    out.total.gaussian_mean += d.gaussian_mean;
    // The model tolerance is one error common to every scan: its variance adds across them
    // as (sum of the means)^2, not as the sum of their squares.
    out.total.gaussian_var += d.gaussian_var - Square(kNoiseModelTolerance * noise_mean);
    noise_total += noise_mean;
    out.per_scan.push_back(std::move(d));
  }
  out.total.gaussian_var += Square(kNoiseModelTolerance * noise_total);
  out.total.lambda = Eigenvalues(W * N_total * W);
  return out;
}

namespace {

// d^2 = x' C^+ x over the directions C determines (the header's kNullEigenvalue), on
// unit-diagonal scaling; *rank their number.
double Mahalanobis(const Eigen::VectorXd& x, const MatrixXd& C, int* rank) {
  const int n = static_cast<int>(x.size());
  Eigen::VectorXd scale(n);
  for (int a = 0; a < n; ++a) scale[a] = C(a, a) > 0.0 ? 1.0 / std::sqrt(C(a, a)) : 0.0;
  const MatrixXd Cn = scale.asDiagonal() * C * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (Cn + Cn.transpose()));
  CHECK_EQ(eig.info(), Eigen::Success);
  const Eigen::VectorXd y = eig.eigenvectors().transpose() * scale.asDiagonal() * x;
  const double top = eig.eigenvalues().maxCoeff();
  double d2 = 0.0;
  *rank = 0;
  for (int a = 0; a < n; ++a) {
    if (!(eig.eigenvalues()[a] > kNullEigenvalue * top)) continue;
    d2 += y[a] * y[a] / eig.eigenvalues()[a];
    ++*rank;
  }
  return d2;
}

ParameterTest TestParameters(const std::vector<int>& all, const std::vector<int>& subset,
                             const Eigen::VectorXd& shift, const MatrixXd& cov, double alpha) {
  ParameterTest t;
  std::vector<int> at;
  for (size_t a = 0; a < all.size(); ++a) {
    if (std::find(subset.begin(), subset.end(), all[a]) != subset.end()) {
      at.push_back(static_cast<int>(a));
      t.params.push_back(all[a]);
    }
  }
  if (at.empty()) return t;
  Eigen::VectorXd x(at.size());
  MatrixXd C(at.size(), at.size());
  for (size_t a = 0; a < at.size(); ++a) {
    x[a] = shift[at[a]];
    for (size_t b = 0; b < at.size(); ++b) C(a, b) = cov(at[a], at[b]);
  }
  t.d2 = Mahalanobis(x, C, &t.dof);
  if (t.dof == 0) return t;
  t.threshold = ChiSquareQuantile(1.0 - alpha, t.dof);
  t.p_value = ChiSquareUpperTail(t.d2, t.dof);
  t.passed = t.d2 <= t.threshold;
  return t;
}

}  // namespace

VerifyResult VerifyCalibration(const ScanSet& scans, const CalibrationOptions& requested,
                               const ParameterCovariance& calibration,
                               double calibration_sigma_v_px, const VerifyOptions& verify,
                               const std::atomic<bool>* cancel) {
  VerifyResult out;
  out.false_alarm = verify.false_alarm;
  if (const std::string e = verify.Check(); !e.empty()) {
    out.warnings.push_back("invalid verify options: " + e);
    return out;
  }
  if (requested.uncertainty.robot_model == RobotErrorModel::kArm) {
    // Test 1's expectation takes one rigid error per scan (below); the arm's error is shared by
    // every scan (solver/covariance.h), which it does not model yet.
    out.warnings.push_back(
        "uncertainty.robot_model \"arm\": verify's tests take the robot's error as one rigid "
        "error per scan; give verify a configuration with \"rigid_per_scan\" and the arm's "
        "per-scan accuracy (u_robot_mm, u_robot_deg, u_jitter_mm)");
    return out;
  }
  CalibrationOptions options = requested;
  // The statistics below decide, not DEV_max (a bound set for the calibration's own scans):
  // the located fit counts as converged when its solve did.
  const double dev_max_mm = options.dev_max_mm;
  options.dev_max_mm = std::numeric_limits<double>::infinity();
  if (const std::optional<DataProblem> p = AdaptToScans(scans, &options)) {
    out.warnings.push_back("invalid options: " + p->place + " " + p->what);
    return out;
  }
  // The calibration's covariance: its held part (intrinsics, hand-eye) and the plate's.
  std::vector<int> held, held_at, plate_at(kPoseSize, -1);
  for (size_t a = 0; a < calibration.params.size(); ++a) {
    const int i = calibration.params[a];
    if (i < kPlateOffset) {
      held.push_back(i);
      held_at.push_back(static_cast<int>(a));
    } else {
      plate_at[i - kPlateOffset] = static_cast<int>(a);
    }
  }
  const int m = static_cast<int>(held.size());
  MatrixXd Ccc(m, m);
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) Ccc(a, b) = calibration.matrix(held_at[a], held_at[b]);
  }
  const ParameterCovariance held_cov{held, Ccc};

  // 1. Locate the plate with the calibration.
  out.located = LocatePlate(scans, options, m > 0 ? &held_cov : nullptr, {}, cancel);
  const CalibrationResult& fit = out.located.fit;
  if (fit.refused || fit.cancelled) {
    out.warnings = fit.warnings;
    if (fit.cancelled) out.warnings.push_back("cancelled");
    return out;
  }
  out.computed = true;
  if (!fit.covariance.computed) {
    out.holds = false;
    out.consistent = false;
    out.reasons.push_back("the plate could not be located with this calibration (" +
                          (fit.warnings.empty() ? std::string("no solution") : fit.warnings[0]) +
                          "): the calibration does not fit these scans, or the data are bad");
    return out;
  }

  // 2. The located fit's sums, as its covariance took them.
  const Observations obs = BuildObservations(scans, options.clip, options.reduction);
  const ResidualForm form = options.method == SolverMethod::kPowell
                                ? ResidualForm::kHeight
                                : options.lm.final_stage_residual;
  const PlateSurface surface(options.lm.blend_schedule_mm.back());
  // T over every point within kGateRms x the located fit's DEV (a gross outlier beyond), not
  // the final stage's Huber set: a moved hand-eye pushes many points past Huber's c, whose
  // exclusion would hide it.
  out.gate_mm = kGateRms * fit.dev_mm;
  const InformationSums sums =
      AccumulateInformation(obs, fit.values, options.plate, surface, PointLoss::Gated(out.gate_mm),
                            form, options.uncertainty, options.lm.threads);
  // The plate's pose must be determined by the new scans (the tests project it out).
  {
    int rank = 0;
    Mahalanobis(Eigen::VectorXd::Zero(kPoseSize), Sub(sums.H, PlateIndices(), PlateIndices()),
                &rank);
    if (rank < kPoseSize) {
      out.computed = false;
      out.warnings.push_back("these scans do not determine the plate's pose (" +
                             std::to_string(kPoseSize - rank) +
                             " direction(s) undetermined): scan the plate from more "
                             "orientations (the calibration's plan)");
      return out;
    }
  }
  out.sigma_v_measured = sums.noise.triplets >= kMinNoiseTriplets && sums.noise.sigma_v > 0.0;
  out.sigma_v_px = out.sigma_v_measured           ? sums.noise.sigma_v
                   : calibration_sigma_v_px > 0.0 ? calibration_sigma_v_px
                                                  : fit.covariance.sigma_v_px;
  const ConsistencyModel model =
      BuildConsistencyModel(sums, held, Ccc, out.sigma_v_px, options.uncertainty);

  const int n_tests = 1 + (m > 0 ? 1 : 0) + (verify.plate_unmoved ? 1 : 0);
  out.alpha_each = verify.false_alarm / n_tests;

  // Test 1: the residuals.
  out.alpha_consistency = out.alpha_each;
  out.points = sums.points;
  out.statistic_mm2 = sums.sum_sq;
  out.expected_mm2 = model.total.Mean();
  out.robot_share = model.total.lambda.sum() / std::max(1e-300, out.expected_mm2);
  const std::vector<double> draws = DrawSorted(model.total, verify.draws, verify.seed);
  out.threshold_mm2 = Quantile(draws, 1.0 - out.alpha_consistency);
  out.p_value = UpperTail(draws, out.statistic_mm2);
  out.consistent = out.statistic_mm2 <= out.threshold_mm2 && fit.converged;
  const int K = static_cast<int>(sums.scans.size());
  for (int k = 0; k < K; ++k) {
    const ScanInformation& s = sums.scans[k];
    ScanCheck c;
    c.id = k < static_cast<int>(scans.scans.size()) ? scans.scans[k].id : std::to_string(k);
    c.points = s.points;
    c.statistic_mm2 = s.sum_sq;
    c.expected_mm2 = model.per_scan[k].Mean();
    c.mean_mm = s.points > 0 ? s.sum_r / static_cast<double>(s.points) : 0.0;
    const std::vector<double> dk =
        DrawSorted(model.per_scan[k], std::max(1000, verify.draws / 5), verify.seed + 1 + k);
    c.threshold_mm2 = Quantile(dk, 1.0 - out.alpha_consistency / K);
    c.disagrees = c.statistic_mm2 > c.threshold_mm2;
    out.scans.push_back(std::move(c));
  }

  // Test 2: the calibration's parameters, the plate profiled out.
  const std::vector<int> q = PlateIndices();
  const MatrixXd Hinv = Sub(sums.H, q, q).ldlt().solve(MatrixXd::Identity(kPoseSize, kPoseSize));
  const MatrixXd Kq = m > 0 ? MatrixXd(-Hinv * Sub(sums.H, q, held)) : MatrixXd(kPoseSize, 0);
  out.parameter_shift.fill(std::nan(""));
  out.parameter_shift_std.fill(std::nan(""));
  if (m > 0) {
    std::vector<int> qc = q;
    qc.insert(qc.end(), held.begin(), held.end());
    MatrixXd L = MatrixXd::Zero(m, kPoseSize + m);
    L.leftCols(kPoseSize) = Kq.transpose();  // -H_cq H_qq^-1
    L.rightCols(m).setIdentity();
    const MatrixXd H_all = Sub(sums.H, qc, qc);
    const MatrixXd H_c = Sub(sums.H, qc, held);  // H_.c
    const double s2 = out.sigma_v_px * out.sigma_v_px;
    const MatrixXd middle =
        s2 * Sub(sums.Hs, qc, qc) + Sub(sums.B, qc, qc) + H_c * Ccc * H_c.transpose();
    Eigen::VectorXd Jr(kPoseSize + m);
    for (int a = 0; a < kPoseSize + m; ++a) Jr[a] = sums.Jr[qc[a]];
    const MatrixXd S = L * H_all * L.transpose();
    const MatrixXd S_inv = S.ldlt().solve(MatrixXd::Identity(m, m));
    const Eigen::VectorXd shift = -S_inv * (L * Jr);
    const MatrixXd cov = S_inv * L * middle * L.transpose() * S_inv;
    for (int a = 0; a < m; ++a) {
      out.parameter_shift[held[a]] = shift[a];
      out.parameter_shift_std[held[a]] = std::sqrt(std::max(0.0, cov(a, a)));
    }
    std::vector<int> he, in;
    for (int i : held) (i >= kHandEyeOffset ? he : in).push_back(i);
    out.parameters = TestParameters(held, held, shift, cov, out.alpha_each);
    out.hand_eye = TestParameters(held, he, shift, cov, out.alpha_each);
    out.intrinsics = TestParameters(held, in, shift, cov, out.alpha_each);
  }

  // Test 3: the plate where the calibration found it.
  MatrixXd Cqq = MatrixXd::Zero(kPoseSize, kPoseSize), Ccq = MatrixXd::Zero(m, kPoseSize);
  for (int a = 0; a < kPoseSize; ++a) {
    if (plate_at[a] < 0) continue;
    for (int b = 0; b < kPoseSize; ++b) {
      if (plate_at[b] >= 0) Cqq(a, b) = calibration.matrix(plate_at[a], plate_at[b]);
    }
    for (int c = 0; c < m; ++c) Ccq(c, a) = calibration.matrix(held_at[c], plate_at[a]);
  }
  MatrixXd Cdq = out.located.fit_covariance + Cqq;
  if (m > 0) {
    const MatrixXd KC = Kq * Ccq;
    Cdq += Kq * Ccc * Kq.transpose() - KC - KC.transpose();
  }
  Eigen::VectorXd dq(kPoseSize);
  for (int k = 0; k < kPoseSize; ++k) {
    dq[k] = fit.values[kPlateOffset + k] - requested.values[kPlateOffset + k];
    out.plate_shift[k] = dq[k];
    out.plate_shift_std[k] = std::sqrt(std::max(0.0, Cdq(k, k)));
  }
  int plate_rank = 0;
  out.plate_d2 = Mahalanobis(dq, Cdq, &plate_rank);
  out.plate_tested = verify.plate_unmoved && plate_rank > 0;
  if (out.plate_tested) {
    out.plate_threshold = ChiSquareQuantile(1.0 - out.alpha_each, plate_rank);
    out.plate_p_value = ChiSquareUpperTail(out.plate_d2, plate_rank);
    out.plate_in_place = out.plate_d2 <= out.plate_threshold;
  }
  out.holds = out.consistent && out.parameters.passed && out.plate_in_place;

  // The decision in words.
  const double ratio = out.statistic_mm2 / out.expected_mm2;
  const double translation = dq.head<3>().norm();
  const double rotation = dq.tail<3>().norm();
  if (!fit.converged) {
    out.reasons.push_back(
        "the plate could not be located with this calibration (the solve did "
        "not converge: " +
        (fit.warnings.empty() ? std::string("no reason given") : fit.warnings[0]) + ")");
  }
  out.reasons.push_back(
      std::string(out.consistent ? "the residuals are within" : "the residuals exceed") +
      " what the detection noise, the stated robot accuracy and the calibration's uncertainty "
      "allow: their sum of squares is " +
      General(ratio) + " x its expectation (" + General(out.statistic_mm2) + " mm^2, threshold " +
      General(out.threshold_mm2) + " mm^2, p = " + General(out.p_value) + ")");
  std::vector<const ScanCheck*> bad;
  for (const ScanCheck& c : out.scans) {
    if (c.disagrees) bad.push_back(&c);
  }
  std::sort(bad.begin(), bad.end(), [](const ScanCheck* a, const ScanCheck* b) {
    return a->statistic_mm2 / a->expected_mm2 > b->statistic_mm2 / b->expected_mm2;
  });
  if (!bad.empty()) {
    std::string s =
        std::to_string(bad.size()) + " of " + std::to_string(K) + " scans exceed their own bound: ";
    for (size_t i = 0; i < bad.size() && i < 5; ++i) {
      const ScanCheck& c = *bad[i];
      const double n = static_cast<double>(std::max<size_t>(1, c.points));
      s += (i ? ", " : "") + c.id + " (RMS " + Fixed(1000.0 * std::sqrt(c.statistic_mm2 / n), 1) +
           " um against " + Fixed(1000.0 * std::sqrt(c.expected_mm2 / n), 1) +
           " um expected, mean " + Fixed(1000.0 * c.mean_mm, 1) + " um)";
    }
    if (bad.size() > 5) s += ", ...";
    out.reasons.push_back(s);
  }
  auto shifts = [&](const std::vector<int>& params) {
    std::string d;
    for (int i : params) {
      const double x = out.parameter_shift[i];
      d += std::string(d.empty() ? "" : ", ") + ParamName(i) + " " + (x >= 0 ? "+" : "") +
           General(x, 3) + " +- " + General(out.parameter_shift_std[i], 2) + " " +
           ParamTable()[i].unit;
    }
    return d;
  };
  if (m > 0) {
    out.reasons.push_back(
        std::string(out.parameters.passed ? "the calibration's parameters hold"
                                          : "the scans pull the calibration's parameters away") +
        ": d^2 = " + General(out.parameters.d2) + " against " + General(out.parameters.threshold) +
        " (chi^2, " + std::to_string(out.parameters.dof) + " degrees of freedom, p = " +
        General(out.parameters.p_value) + "); hand-eye p = " + General(out.hand_eye.p_value) +
        (out.intrinsics.dof > 0 ? ", intrinsics p = " + General(out.intrinsics.p_value) : ""));
  }
  const std::string where = Fixed(translation, 3) + " mm and " + Fixed(rotation, 4) +
                            " deg from where the calibration found it";
  if (out.plate_tested) {
    out.reasons.push_back(
        std::string(out.plate_in_place ? "the plate is where the calibration found it"
                                       : "the plate has moved") +
        " (" + where + "; d^2 = " + General(out.plate_d2) + " against " +
        General(out.plate_threshold) + ", p = " + General(out.plate_p_value) + ")");
  } else {
    out.reasons.push_back("the plate is " + where +
                          " (not tested: the plate is not stated unmoved, --plate-unmoved)");
  }

  // What moved.
  if (!out.holds) {
    if (!out.parameters.passed) {
      const bool he_first =
          out.intrinsics.dof == 0 || out.hand_eye.p_value <= out.intrinsics.p_value;
      out.cause = he_first ? LikelyCause::kHandEye : LikelyCause::kIntrinsics;
      const ParameterTest& t = he_first ? out.hand_eye : out.intrinsics;
      out.reasons.push_back(
          std::string("most likely ") +
          (he_first ? "the hand-eye moved (check the sensor's mounting)"
                    : "the sensor's intrinsics changed (a lens, the laser or the camera inside "
                      "the sensor)") +
          "; the new scans pull " + shifts(t.params) + "; recalibrate");
    } else if (!out.plate_in_place) {
      out.cause = LikelyCause::kPlate;
      out.reasons.push_back(
          "the sensor's parameters hold, but the plate moved (or the robot's base, or the "
          "hand-eye in a way these poses cannot tell from a plate move): the located plate is " +
          where);
    } else {
      out.cause = LikelyCause::kUnknown;
      out.reasons.push_back(
          "the calibration's parameters hold but the residuals do not: the robot is less "
          "accurate than stated (uncertainty.u_robot_mm ...), or the data hold what is not the "
          "plate");
    }
  }
  if (fit.dev_mm > dev_max_mm) {
    out.warnings.push_back("DEV " + Fixed(fit.dev_mm, 4) +
                           " mm is above the configuration's DEV_max " + Fixed(dev_max_mm, 3) +
                           " mm (not part of the decision: the tests above are)");
  }
  for (const std::string& w : fit.warnings) out.warnings.push_back(w);
  return out;
}

}  // namespace lpcal
