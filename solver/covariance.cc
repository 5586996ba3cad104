#include "solver/covariance.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>

#include "model/transform_chain.h"
#include "solver/point_loss.h"
#include "solver/profile_cost.h"
#include "solver/triangular_factor.h"

namespace lpcal {

namespace {

constexpr int P = kNumParams;
using RowJ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// R <- the triangular factor of [R; rows] (Householder QR, solver/triangular_factor.h), so
// that R^T R gains rows^T rows. R is P x P upper triangular; rows has P columns.
void AppendRows(const Eigen::MatrixXd& rows, Eigen::MatrixXd* R) {
  if (rows.rows() == 0) return;
  TriangularFactor f(static_cast<int>(R->cols()));
  f.AddRows(*R);
  f.AddRows(rows);
  *R = f.R();
}

// One profile's residuals r (plain squares; the loss decides what each point counts for) and
// their Jacobian in the twist form (solver/profile_cost.h: J over the intrinsics, the twist
// rows G and the profile's map T, J_pose = G T) at `parameters`, the detection form's scales
// s_i held at them; with `with_slopes` the s_i = de/dv in either form (the detection noise's
// weight: the height residual moves by the same e' delta to first order). Buffers reused
// across calls.
struct ProfileEvaluation {
  RowJ j0, twist;
  Eigen::Matrix<double, ProfileCost::kTwistSize, 2 * kPoseSize, Eigen::RowMajor> map;
  std::vector<double> r, scales;
  // Row i of J over every kNumParams column.
  Eigen::Matrix<double, P, 1> Row(int i) const {
    Eigen::Matrix<double, P, 1> a;
    a.segment<kNumIntrinsics>(kIntrinsicOffset) = j0.row(i).transpose();
    a.segment<2 * kPoseSize>(kHandEyeOffset) = map.transpose() * twist.row(i).transpose();
    return a;
  }
};

// `rows` (non-empty, the detection form): the final stage's roots, the Newton starts.
void EvaluateProfile(const Observations& obs, const ProfileObservation& po,
                     const PlateGeometry& plate, const PlateSurface& surface, ResidualForm form,
                     const double* const parameters[3], bool with_slopes, ProfileEvaluation* out,
                     const FinalStageRows* rows = nullptr) {
  const int n = static_cast<int>(po.end - po.begin);
  const bool detection = form == ResidualForm::kDetection;
  out->scales.resize(n);
  // The final stage's own scales (FinalStageRows), else the slopes at `parameters`.
  const bool stage_scales = detection && rows != nullptr && !rows->scales.empty();
  if (stage_scales) {
    std::copy(rows->scales.begin() + po.begin, rows->scales.begin() + po.end, out->scales.begin());
  }
  const std::unique_ptr<ProfileCost> cost(ProfileCost::Of(
      obs, po, plate, surface, PointLoss::Squared(), detection ? out->scales.data() : nullptr));
  if (detection && rows != nullptr && !rows->empty()) {
    cost->WarmStart(rows->roots.data() + po.begin);
  }
  if (!stage_scales && (detection || with_slopes)) {
    cost->DetectionScales(parameters, out->scales.data());
  }
  out->r.resize(n);
  out->j0.resize(n, kNumIntrinsics);
  out->twist.resize(n, ProfileCost::kTwistSize);
  CHECK(cost->EvaluateTwist(parameters, out->r.data(), out->j0.data(), out->twist.data(),
                            out->map.data()));
}

// The reduced columns of a profile (the twist form): the intrinsics `intr` of the
// observations' kind, then G's six. E (|intr| + 6 x kNumParams) maps a reduced row to the
// full one, a = E^T [J_intr | G]_i; a triangular factor F of the reduced rows gives F E, of
// the same F^T F over the full columns.
Eigen::MatrixXd TwistExpansion(const std::vector<int>& intr, const ProfileEvaluation& pe) {
  const int qi = static_cast<int>(intr.size());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(qi + ProfileCost::kTwistSize, P);
  for (int t = 0; t < qi; ++t) E(t, intr[t]) = 1.0;
  E.block(qi, kHandEyeOffset, ProfileCost::kTwistSize, 2 * kPoseSize) = pe.map;
  return E;
}

// The map from a block's columns [J_q | L] (K - 1 = q + 3 of them) to eta = [g, L], g = -J_xyz
// (X_BR, Y_BR, Z_BR at xyz among the q).
Eigen::MatrixXd ProfileEta(int xyz, int q) {
  Eigen::MatrixXd Keta = Eigen::MatrixXd::Zero(q + 3, 6);
  for (int t = 0; t < 3; ++t) {
    Keta(xyz + t, t) = -1.0;
    Keta(q + t, 3 + t) = 1.0;
  }
  return Keta;
}

// One scan's share of the sums (deterministic: its profiles in order): what is kept per scan
// (ScanInformation, the header) and what only adds up.
struct ScanSums {
  ScanInformation info;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(P, P);  // R^T R = H (QR of the scan's J)
  Eigen::MatrixXd O = Eigen::MatrixXd::Zero(P, P);  // sum over pulled points psi^2 a a^T
  Eigen::VectorXd Jpsi = Eigen::VectorXd::Zero(P);  // sum over pulled points psi a
  Eigen::MatrixXd Hg = Eigen::MatrixXd::Zero(P, kNumPlateTolerances);  // sum a dr/dg
  size_t pulled = 0;
  std::string unreachable;  // the arm model could not reach a profile's pose (its message)
  ScanSums() {
    info.H = info.Hs = info.Jit = Eigen::MatrixXd::Zero(P, P);
    info.C = Eigen::MatrixXd::Zero(P, 6);
    info.E = info.Es = Eigen::MatrixXd::Zero(6, 6);
    info.Jr = Eigen::VectorXd::Zero(P);
  }
};

// The columns of J that the observations' kind can fill (image_v: every camera intrinsic and
// the poses, never sx, sz; sensor_xz: sx, sz and the poses): the others are zero by
// construction, so the block products below leave them out. With `wanted`, an intrinsic it
// does not name is left out too (AccumulateInformation); the poses' columns always stay.
std::vector<int> StructuralColumns(bool sensor_xz, const ParamFlags* wanted) {
  std::vector<int> cols;
  for (int c = 0; c < P; ++c) {
    const bool intrinsic = c >= kIntrinsicOffset && c < kIntrinsicOffset + kNumIntrinsics;
    const bool camera = c >= kIntrinsicOffset && c < kIntrinsicOffset + kNumCameraIntrinsics;
    const bool factory = c == kSX || c == kSZ;
    if ((sensor_xz && camera) || (!sensor_xz && factory)) continue;
    if (intrinsic && wanted != nullptr && !(*wanted)[c]) continue;
    cols.push_back(c);
  }
  return cols;
}

// The intrinsics among `cols`.
std::vector<int> IntrinsicColumns(const std::vector<int>& cols) {
  std::vector<int> intr;
  for (int c : cols) {
    if (c >= kIntrinsicOffset && c < kIntrinsicOffset + kNumIntrinsics) intr.push_back(c);
  }
  return intr;
}

// The sums of one scan, profile by profile in blocks: with q = |cols| columns of J kept and
// K = q + 3 + 1, the rows of a profile's accepted points
//   M = [J_q | L | r]   (L_i = l_i x g_i, the rotation part of eta_i; r_i the residual)
//   W = diag(s_i) [J_q | L]   (points with a finite scale; else a zero row)
// give, through M^T M (a triangular factor, stacked over the profiles: the scan's R_M with
// R_M^T R_M = sum M^T M) and W^T W, every sum of the header: J^T J, J^T eta (eta_i = [g_i,
// L_i], g_i = -J_i over (X_BR, Y_BR, Z_BR)), eta^T eta, J^T r; sum s^2 J^T J and
// sum s^2 eta eta^T; and per profile J^T G_j = -(J^T J)_(:, xyz), G_j^T G_j =
// (J^T J)_(xyz, xyz). R of J is R_M's leading q x q block (QR's first columns depend on the
// first columns only).
// In the twist form. Every column of M but r is a fixed combination of a profile's reduced
// row [J_intr | G]_i (solver/profile_cost.h): J_pose = G T, and with R_BP the plate's
// rotation in base axes, g_i = R_BP w_i and the lever l_i = R_BS P_S = R_BP (R_PS P_S), so
//   L_i = l_i x g_i = R_BP (R_PS P_S x w_i) = R_BP G_rot,i.
// So M = M' X, M' = [J_intr | G | r] (qi + 6 + 1 columns: 19 for image_v, against M's 28),
// X the profile's map, and the triangular factor F' of M' (solver/triangular_factor.h) gives
// F' X with (F' X)^T (F' X) = M^T M; likewise W^T W = X^T (W'^T W') X from the rank update of
// W' = diag(s_i) [J_intr | G] (18 columns against 27).
void AccumulateScan(const Observations& obs, const std::vector<size_t>& profiles,
                    const ParamVector& values, const PlateGeometry& plate,
                    const PlateSurface& surface, const PointLoss& loss, ResidualForm form,
                    const std::array<bool, kNumPlateTolerances>& tolerances,
                    const UncertaintyOptions& options, const FinalStageRows* final_rows,
                    const ParamFlags* wanted, ScanSums* out) {
  const double* intr = values.data() + kIntrinsicOffset;
  const double* he = values.data() + kHandEyeOffset;
  const double* pl = values.data() + kPlateOffset;
  const double* parameters[3] = {intr, he, pl};
  const Rigid3<double> flange_from_sensor = RigidFromPose(he);
  const Rigid3<double> base_from_plate = RigidFromPose(pl);
  ScanInformation& info = out->info;
  const std::vector<int> cols = StructuralColumns(obs.sensor_xz, wanted);
  const std::vector<int> intr_cols = IntrinsicColumns(cols);
  const int q = static_cast<int>(cols.size());
  const int K = q + 4;
  const int qi = static_cast<int>(intr_cols.size());
  const int Kr = qi + ProfileCost::kTwistSize + 1;  // M' = [J_intr | G | r]
  int xyz = 0;  // the index of X_BR among cols (Y_BR, Z_BR follow)
  while (cols[xyz] != kPlateOffset) ++xyz;
  ProfileEvaluation pe;
  const std::vector<double>& r = pe.r;
  const std::vector<double>& scales = pe.scales;
  TriangularFactor profile_factor(Kr), scan_factor(K);
  Eigen::MatrixXd W;
  Eigen::MatrixXd WtW = Eigen::MatrixXd::Zero(K - 1, K - 1);  // sum W^T W
  Eigen::MatrixXd WtW_lower(Kr - 1, Kr - 1);                  // one profile's W'^T W', lower
  Eigen::MatrixXd Jit = Eigen::MatrixXd::Zero(q, q);
  Eigen::MatrixXd Hg_reduced(Kr - 1, kNumPlateTolerances);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(Kr, K);  // M = M' X (the comment above)
  X(Kr - 1, K - 1) = 1.0;
  for (int c = 0; c < 3; ++c) {
    for (int a = 0; a < 3; ++a) X(qi + a, q + c) = base_from_plate.R[3 * c + a];  // R_BP
  }
  std::vector<double> row(Kr);
  const bool detection = form == ResidualForm::kDetection;
  const Eigen::MatrixXd Keta = ProfileEta(xyz, q);  // [J_q | L] -> eta
  // The arm model (the header): each profile's joints, and the sums of C_j A_j.
  const bool arm = options.robot_model == RobotErrorModel::kArm;
  std::vector<JointAngles> joints;
  Eigen::MatrixXd arm_D, arm_noise;
  if (arm) {
    std::vector<Rigid3<double>> poses;
    for (size_t k : profiles) poses.push_back(obs.profiles[k].base_from_flange);
    size_t failed = 0;
    if (!JointsAlongPoses(options.arm, poses, options.arm_branch, &joints, &failed)) {
      out->unreachable =
          "the arm model (uncertainty.arm) does not reach the recorded pose of scan " +
          std::to_string(obs.profiles[profiles[failed]].scan) + ", profile " +
          std::to_string(obs.profiles[profiles[failed]].profile) +
          " from its branch (uncertainty.arm.dh, branch_deg)";
      return;
    }
    arm_D = Eigen::MatrixXd::Zero(q, kArmCellErrors);
    arm_noise = Eigen::MatrixXd::Zero(q, q);
  }
  size_t profile_in_scan = 0;
  for (size_t k : profiles) {
    const size_t in_scan = profile_in_scan++;
    const ProfileObservation& po = obs.profiles[k];
    const int n = static_cast<int>(po.end - po.begin);
    EvaluateProfile(obs, po, plate, surface, form, parameters, true, &pe, final_rows);
    // dr/dg of the stated plate tolerances, by central differences (same scales s_i).
    std::array<std::vector<double>, kNumPlateTolerances> dr_dg;
    for (int g = 0; g < kNumPlateTolerances; ++g) {
      if (!tolerances[g]) continue;
      std::vector<double> up(n), down(n);
      for (const auto& [sign, out_r] : {std::pair{1.0, &up}, std::pair{-1.0, &down}}) {
        const std::unique_ptr<ProfileCost> moved(
            ProfileCost::Of(obs, po, PlateWithTolerance(plate, g, sign * kPlateStepMm), surface,
                            PointLoss::Squared(), detection ? pe.scales.data() : nullptr));
        CHECK(moved->Evaluate(parameters, out_r->data(), nullptr));
      }
      dr_dg[g].resize(n);
      for (int i = 0; i < n; ++i) dr_dg[g][i] = (up[i] - down[i]) / (2.0 * kPlateStepMm);
    }
    profile_factor.Reset(Kr);
    W.resize(n, Kr - 1);
    Hg_reduced.setZero();
    int rows = 0;
    const PointLoss profile_loss = loss.ForProfile(k);
    for (int i = 0; i < n; ++i) {
      const double e = std::abs(r[i]);
      const bool gated = loss.kind == PointLoss::Kind::kGated;
      const double c = profile_loss.AtSlope(scales[i]).scale;  // Huber's c_i (point_loss.h)
      const bool inside =
          loss.kind == PointLoss::Kind::kSquared || (gated ? e < loss.scale : e <= c);
      if (!inside && (gated || !std::isfinite(r[i]))) continue;  // no residual, no slope
      if (!inside) {  // Huber beyond c: a constant pull psi = c sign(e), no slope (psi' = 0)
        const Eigen::Matrix<double, P, 1> a = pe.Row(i);
        out->O.noalias() += c * c * a * a.transpose();
        out->Jpsi += (r[i] < 0.0 ? -c : c) * a;
        ++out->pulled;
        continue;
      }
      for (int t = 0; t < qi; ++t) row[t] = pe.j0(i, intr_cols[t]);
      for (int t = 0; t < ProfileCost::kTwistSize; ++t) row[qi + t] = pe.twist(i, t);
      row[Kr - 1] = r[i];
      profile_factor.AddRow(row.data());
      for (int t = 0; t < kNumPlateTolerances; ++t) {
        if (!tolerances[t] || !std::isfinite(dr_dg[t][i])) continue;
        for (int u = 0; u < Kr - 1; ++u) Hg_reduced(u, t) += row[u] * dr_dg[t][i];
      }
      const double s = scales[i];
      if (std::isfinite(s)) {  // no root (an outlier within the gate): no weight
        for (int u = 0; u < Kr - 1; ++u) W(rows, u) = s * row[u];
        info.sum_s2 += s * s;
        info.sum_s4 += s * s * s * s;
      } else {
        W.row(rows).setZero();
      }
      info.sum_sq += r[i] * r[i];
      info.sum_r += r[i];
      ++info.points;
      ++rows;
    }
    if (rows == 0) continue;
    // The profile's map X (the comment above): J_q's columns of E, L's of R_BP, r's.
    const Eigen::MatrixXd E = TwistExpansion(intr_cols, pe);
    for (int t = 0; t < q; ++t) X.block(0, t, Kr - 1, 1) = E.col(cols[t]);
    if (out->Hg.size() > 0) out->Hg.noalias() += E.transpose() * Hg_reduced;
    // The profile's factor of M, for J^T G_j; then into the scan's.
    const Eigen::MatrixXd Rp = profile_factor.R() * X;  // Kr x K, Rp^T Rp = M^T M
    const Eigen::MatrixXd D = -(Rp.leftCols(q).transpose() * Rp.middleCols(xyz, 3));  // J^T G_j
    const Eigen::Matrix3d GtG = Rp.middleCols(xyz, 3).transpose() * Rp.middleCols(xyz, 3);
    Jit.noalias() += D * D.transpose();
    info.jitter4 += GtG.squaredNorm();
    info.g2 += GtG.trace();
    if (arm) {  // C_j = J^T J_eta over the profile; eta_j = A_j (cell errors, joint noise)
      const Eigen::MatrixXd Mp = Rp.transpose() * Rp;
      const Eigen::MatrixXd Cj = Mp.topLeftCorner(q, K - 1) * Keta;
      const Eigen::MatrixXd Ej = Keta.transpose() * Mp.topLeftCorner(K - 1, K - 1) * Keta;
      const ArmErrorMatrix A = ArmErrorPerStd(options, joints[in_scan], flange_from_sensor.t);
      arm_D.noalias() += Cj * A.leftCols(kArmCellErrors);
      const Eigen::MatrixXd Cn = Cj * A.rightCols(kArmErrorParams - kArmCellErrors);
      arm_noise.noalias() += Cn * Cn.transpose();
      info.arm_trace += (Ej * A * A.transpose()).trace();
    }
    scan_factor.AddRows(Rp);
    WtW_lower.setZero();
    WtW_lower.selfadjointView<Eigen::Lower>().rankUpdate(W.topRows(rows).transpose());
    const Eigen::MatrixXd Xw = X.topLeftCorner(Kr - 1, K - 1);
    WtW.noalias() += Xw.transpose() * WtW_lower.selfadjointView<Eigen::Lower>() * Xw;
  }
  // Back to the header's layout: eta = [g, L] with g = -J_xyz.
  const Eigen::MatrixXd& Rm = scan_factor.R();
  const Eigen::MatrixXd MtM = Rm.transpose() * Rm;
  if (arm) {
    info.arm_D = Eigen::MatrixXd::Zero(P, kArmCellErrors);
    info.arm_noise = Eigen::MatrixXd::Zero(P, P);
    for (int t = 0; t < q; ++t) {
      info.arm_D.row(cols[t]) = arm_D.row(t);
      for (int u = 0; u < q; ++u) info.arm_noise(cols[t], cols[u]) = arm_noise(t, u);
    }
  }
  const Eigen::MatrixXd Mj = MtM.topLeftCorner(K - 1, K - 1);
  for (int t = 0; t < q; ++t) {
    for (int u = 0; u < q; ++u) {
      info.H(cols[t], cols[u]) = MtM(t, u);
      info.Hs(cols[t], cols[u]) = WtW(t, u);
      info.Jit(cols[t], cols[u]) = Jit(t, u);
      out->R(cols[t], cols[u]) = Rm(t, u);
    }
    info.Jr[cols[t]] = MtM(t, K - 1);
    info.C.row(cols[t]) = Mj.row(t) * Keta;
  }
  info.E = Keta.transpose() * Mj * Keta;
  info.Es = Keta.transpose() * WtW * Keta;
}

}  // namespace

InformationSums AccumulateInformation(const Observations& obs, const ParamVector& values,
                                      const PlateGeometry& plate, const PlateSurface& surface,
                                      const PointLoss& loss, ResidualForm form,
                                      const UncertaintyOptions& options, int threads,
                                      const FinalStageRows* rows, const ParamFlags* wanted) {
  CHECK(loss.kind != PointLoss::Kind::kCauchy) << "no final-stage covariance under Cauchy";
  CHECK(rows == nullptr || rows->empty() || rows->roots.size() == obs.NumPoints());
  CHECK(rows == nullptr || rows->scales.empty() || rows->scales.size() == obs.NumPoints());
  const std::array<bool, kNumPlateTolerances> tolerances = {options.u_plate_pitch_mm > 0.0,
                                                            options.u_plate_depth_mm > 0.0,
                                                            options.u_plate_flatness_mm > 0.0};
  int n_scans = 0;
  for (const ProfileObservation& po : obs.profiles) n_scans = std::max(n_scans, po.scan + 1);
  std::vector<std::vector<size_t>> by_scan(n_scans);
  for (size_t k = 0; k < obs.profiles.size(); ++k) by_scan[obs.profiles[k].scan].push_back(k);
  std::vector<ScanSums> per_scan(n_scans);
  ParallelFor(
      n_scans, threads,
      [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
          AccumulateScan(obs, by_scan[s], values, plate, surface, loss, form, tolerances, options,
                         rows, wanted, &per_scan[s]);
        }
      },
      1);  // one scan per chunk: 15 scans share the threads
  const double ut2 = options.u_robot_mm * options.u_robot_mm;
  const double ur = options.u_robot_deg * kDegToRad;
  const double ur2 = ur * ur;
  const double uj2 = options.u_jitter_mm * options.u_jitter_mm;
  Eigen::Matrix<double, 6, 1> u_diag;
  u_diag << ut2, ut2, ut2, ur2, ur2, ur2;
  InformationSums sums;
  sums.H = Eigen::MatrixXd::Zero(P, P);
  sums.B = Eigen::MatrixXd::Zero(P, P);
  sums.Hs = Eigen::MatrixXd::Zero(P, P);
  sums.R = Eigen::MatrixXd::Zero(P, P);
  sums.O = Eigen::MatrixXd::Zero(P, P);
  sums.Jr = Eigen::VectorXd::Zero(P);
  sums.Jpsi = Eigen::VectorXd::Zero(P);
  if (tolerances[0] || tolerances[1] || tolerances[2])
    sums.Hg = Eigen::MatrixXd::Zero(P, kNumPlateTolerances);
  // The arm's cell errors are shared by every scan: their sum D = sum_j C_j A_j over all.
  const bool arm = options.robot_model == RobotErrorModel::kArm;
  Eigen::MatrixXd arm_D = Eigen::MatrixXd::Zero(P, kArmCellErrors);
  for (ScanSums& scan : per_scan) {  // in scan order: the same sums on any thread count
    if (!scan.unreachable.empty() && sums.arm_unreachable.empty()) {
      sums.arm_unreachable = scan.unreachable;
    }
    const ScanInformation& s = scan.info;
    if (arm && s.arm_D.size() > 0) {
      arm_D += s.arm_D;
      sums.B += s.arm_noise;
      sums.trace_robot += s.arm_trace;
    }
    sums.H += s.H;
    AppendRows(scan.R, &sums.R);
    sums.Hs += s.Hs;
    sums.sum_s2 += s.sum_s2;
    sums.B += s.C * u_diag.asDiagonal() * s.C.transpose() + uj2 * s.Jit;
    sums.trace_robot += (u_diag.asDiagonal() * s.E).trace() + uj2 * s.g2;
    sums.sum_sq += s.sum_sq;
    sums.points += s.points;
    sums.Jr += s.Jr;
    sums.O += scan.O;
    sums.Jpsi += scan.Jpsi;
    if (sums.Hg.size() > 0) sums.Hg += scan.Hg;
    sums.pulled += scan.pulled;
    sums.scans.push_back(std::move(scan.info));
  }
  if (arm) sums.B += arm_D * arm_D.transpose();  // the columns of A already per unit std
  sums.noise = MeasureDetectionNoise(obs, values, plate, threads);
  return sums;
}

Eigen::MatrixXd SquareRootInformation(const Observations& obs, const ParamVector& values,
                                      const PlateGeometry& plate, const PlateSurface& surface,
                                      ResidualForm form, int profile_stride, int threads) {
  CHECK_GE(profile_stride, 1);
  const double* parameters[3] = {values.data() + kIntrinsicOffset, values.data() + kHandEyeOffset,
                                 values.data() + kPlateOffset};
  const size_t stride = static_cast<size_t>(profile_stride);
  // One R per profile used (in parallel), then stacked in profile order: the same R on any
  // thread count.
  // Per profile in the twist form (AccumulateScan): the factor F' of its rows [J_intr | G],
  // then F' E over every column.
  std::vector<int> intr(kNumIntrinsics);
  for (int c = 0; c < kNumIntrinsics; ++c) intr[c] = kIntrinsicOffset + c;
  const int Kr = kNumIntrinsics + ProfileCost::kTwistSize;
  std::vector<Eigen::MatrixXd> per_profile(obs.profiles.size());
  ParallelFor(obs.profiles.size(), threads, [&](size_t begin, size_t end) {
    ProfileEvaluation pe;
    TriangularFactor factor(Kr);
    std::vector<double> row(Kr);
    for (size_t k = begin; k < end; ++k) {
      if (k % stride != 0) continue;
      const ProfileObservation& po = obs.profiles[k];
      const int n = static_cast<int>(po.end - po.begin);
      EvaluateProfile(obs, po, plate, surface, form, parameters, false, &pe);
      factor.Reset(Kr);
      for (int i = 0; i < n; ++i) {
        if (!std::isfinite(pe.r[i])) continue;
        for (int t = 0; t < kNumIntrinsics; ++t) row[t] = pe.j0(i, t);
        for (int t = 0; t < ProfileCost::kTwistSize; ++t) row[kNumIntrinsics + t] = pe.twist(i, t);
        factor.AddRow(row.data());
      }
      per_profile[k] = factor.R() * TwistExpansion(intr, pe);
    }
  });
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(P, P);
  for (const Eigen::MatrixXd& Rk : per_profile) {
    if (Rk.size() > 0) AppendRows(Rk, &R);
  }
  return R;
}

CovarianceEstimate CovarianceFromInformation(const InformationSums& sums, const ParamFlags& free,
                                             const ParamVector& weights,
                                             const UncertaintyOptions& options,
                                             const ParamVector& stated_u) {
  CovarianceEstimate c;
  c.estimate = options.estimate;
  for (int i = 0; i < P; ++i) {
    if (free[i]) c.params.push_back(i);
  }
  const int p = static_cast<int>(c.params.size());
  c.points = sums.points;
  c.information = sums.H;
  if (!sums.arm_unreachable.empty()) {
    c.warnings.push_back("no covariance: " + sums.arm_unreachable);
    return c;
  }
  if (p == 0 || sums.points <= static_cast<size_t>(p)) {
    c.warnings.push_back("no covariance: " + std::to_string(sums.points) + " points for " +
                         std::to_string(p) + " free parameters");
    return c;
  }
  const bool weighted = sums.sum_s2 > 0.0;  // else homoscedastic: H_s = H
  const Eigen::MatrixXd& Hs_all = weighted ? sums.Hs : sums.H;
  Eigen::MatrixXd H(p, p), B(p, p), Hs(p, p);
  Eigen::VectorXd w(p);
  for (int a = 0; a < p; ++a) {
    w[a] = weights[c.params[a]];
    for (int b = 0; b < p; ++b) {
      H(a, b) = sums.H(c.params[a], c.params[b]);
      B(a, b) = sums.B(c.params[a], c.params[b]);
      Hs(a, b) = Hs_all(c.params[a], c.params[b]);
    }
  }
  // R_f: the free columns of R, R_f^T R_f = H (the header's square-root information).
  Eigen::MatrixXd Rf(P, p);
  if (sums.R.size() == P * P) {
    for (int a = 0; a < p; ++a) Rf.col(a) = sums.R.col(c.params[a]);
  } else {  // sums built by hand: a square root of H, with H's rounding floor
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    CHECK_EQ(eig.info(), Eigen::Success);
    Rf = Eigen::MatrixXd::Zero(P, p);
    Rf.topRows(p) =
        eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  }
  // The reported singular values: J scaled by the paper's weights.
  {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rf * w.asDiagonal());
    c.singular_values = svd.singularValues();
  }
  // Rank and directions: J with unit columns, J_n = J N, N = diag(1 / |J_a|).
  Eigen::VectorXd n(p);
  for (int a = 0; a < p; ++a) n[a] = H(a, a) > 0.0 ? 1.0 / std::sqrt(H(a, a)) : 0.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rf * n.asDiagonal(), Eigen::ComputeThinV);
  c.normalized_singular_values = svd.singularValues();  // descending
  c.singular_vectors = svd.matrixV();
  const double s_max = c.normalized_singular_values[0];
  Eigen::MatrixXd Hn_pinv = Eigen::MatrixXd::Zero(p, p);
  c.undetermined.assign(p, false);
  for (int k = 0; k < p; ++k) {
    const double s = c.normalized_singular_values[k];
    if (s_max > 0.0 && s >= options.svd_threshold * s_max) {
      ++c.rank;
      Hn_pinv.noalias() +=
          c.singular_vectors.col(k) * c.singular_vectors.col(k).transpose() / (s * s);
    } else {
      for (int a = 0; a < p; ++a) {
        if (std::abs(c.singular_vectors(a, k)) >= kDirectionComponent) c.undetermined[a] = true;
      }
    }
  }
  const Eigen::MatrixXd H_pinv = n.asDiagonal() * Hn_pinv * n.asDiagonal();
  const double dof = static_cast<double>(sums.points) - c.rank;
  c.s2_mm2 = sums.sum_sq / dof;
  c.independent = c.s2_mm2 * H_pinv;
  // The points Huber pulls with a constant force (beyond its c): H^+ O H^+ in both estimates.
  const bool pulled = sums.O.rows() == P && sums.pulled > 0;
  Eigen::MatrixXd Op = Eigen::MatrixXd::Zero(p, p);
  if (pulled) {
    for (int a = 0; a < p; ++a) {
      for (int b = 0; b < p; ++b) Op(a, b) = sums.O(c.params[a], c.params[b]);
    }
    c.independent += H_pinv * Op * H_pinv;
  }
  c.points_pulled = sums.pulled;
  // The robot's predicted share of the residuals (what the fit could not absorb).
  const double robot_residual = sums.trace_robot - (H_pinv * B).trace();
  if (robot_residual > 1.5 * sums.sum_sq) {
    std::ostringstream m;
    m << "the stated robot accuracy ("
      << (options.robot_model == RobotErrorModel::kArm ? "the arm's errors of uncertainty.arm, "
                                                       : "")
      << "u_robot_mm " << options.u_robot_mm << ", u_robot_deg " << options.u_robot_deg
      << ", u_jitter_mm " << options.u_jitter_mm << ") predicts "
      << 100.0 * robot_residual / sums.sum_sq
      << " % of the residuals' sum of squares: it is probably too large, and the robot "
         "estimate of the uncertainty with it";
    c.warnings.push_back(m.str());
  }
  // Detection part: what remains, at least 5 % of s^2 (the realized robot errors of 15
  // scans scatter by ~20 % about their expectation, so the difference is noisy; this part
  // is small beside the robot's in C_rob whenever the robot matters). In px^2 of v, over the
  // weighted degrees of freedom sum s_i^2 - tr(H^+ H_s).
  double sum_s2 = weighted ? sums.sum_s2 : static_cast<double>(sums.points);
  double weighted_dof = sum_s2 - (H_pinv * Hs).trace();
  if (!(weighted_dof > 0.0)) {  // every point its own parameter: no weights to tell apart
    sum_s2 = static_cast<double>(sums.points);
    weighted_dof = dof;
    Hs = H;
  }
  const bool measured = sums.noise.triplets >= kMinNoiseTriplets && sums.noise.sigma_v > 0.0;
  const double sigma_v2 =
      measured ? sums.noise.sigma_v * sums.noise.sigma_v
               : std::max(0.05 * c.s2_mm2 * dof, sums.sum_sq - robot_residual) / weighted_dof;
  if (measured) c.sigma_v_triplets = sums.noise.triplets;
  c.sigma_v_px = std::sqrt(sigma_v2);
  c.sigma2_mm2 = sigma_v2 * sum_s2 / static_cast<double>(sums.points);
  c.robot = sigma_v2 * H_pinv * Hs * H_pinv + H_pinv * (B + Op) * H_pinv;
  // Stated uncertainties of fixed parameters and of the plate: S = -H_pp^+ H_pq,
  // C_stated = S U_q S^T.
  const int Q = P + kNumPlateTolerances;
  Eigen::VectorXd u(Q);
  for (int q = 0; q < P; ++q) u[q] = free[q] ? 0.0 : std::max(0.0, stated_u[q]);
  u[P] = options.u_plate_pitch_mm;
  u[P + 1] = options.u_plate_depth_mm;
  u[P + 2] = options.u_plate_flatness_mm;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(p, Q);
  bool any_stated = false;
  for (int q = 0; q < Q; ++q) {
    if (!(u[q] > 0.0) || (q >= P && sums.Hg.cols() != kNumPlateTolerances)) continue;
    any_stated = true;
    Eigen::VectorXd h(p);
    for (int a = 0; a < p; ++a) h[a] = q < P ? sums.H(c.params[a], q) : sums.Hg(c.params[a], q - P);
    S.col(q) = -H_pinv * h;
  }
  if (any_stated) {
    c.stated = S * u.cwiseAbs2().asDiagonal() * S.transpose();
    c.stated_sensitivity = S;
    c.stated_u = u;
    c.independent += c.stated;
    c.robot += c.stated;
  }
  c.computed = true;
  return c;
}

ArmErrorMatrix ArmErrorPerStd(const UncertaintyOptions& options, const JointAngles& q,
                              const double origin_in_flange[3]) {
  ArmErrorMatrix A;
  FlangeErrorJacobian(options.arm, q, origin_in_flange, A.data());
  const std::array<double, kArmErrorParams> u = ArmErrorStd(options.arm_errors);
  for (int e = 0; e < kArmErrorParams; ++e) A.col(e) *= u[e];
  return A;
}

const char* PlateToleranceName(int g) {
  static const char* const kNames[kNumPlateTolerances] = {"plate_pitch_mm", "plate_depth_mm",
                                                          "plate_flatness_mm"};
  CHECK(g >= 0 && g < kNumPlateTolerances);
  return kNames[g];
}

PlateGeometry PlateWithTolerance(const PlateGeometry& plate, int g, double delta) {
  CHECK(g >= 0 && g < kNumPlateTolerances);
  PlateGeometry out = plate;
  if (g == 0) {
    out.pitch += delta;
  } else if (g == 1) {
    out.depth += delta;
    out.central_depth += delta;
  } else {
    out.bow_mm += delta;
  }
  return out;
}

double CovarianceEstimate::Std(int param) const {
  if (!computed) return std::nan("");
  for (size_t a = 0; a < params.size(); ++a) {
    if (params[a] == param) return StdAt(Chosen(), a);
  }
  return std::nan("");
}

double CovarianceEstimate::StdAt(const Eigen::MatrixXd& m, size_t a) const {
  return undetermined[a] ? std::nan("") : std::sqrt(std::max(0.0, m(a, a)));
}

Eigen::MatrixXd CovarianceEstimate::Correlation() const {
  const Eigen::MatrixXd& C = Chosen();
  Eigen::MatrixXd R = C;
  for (int a = 0; a < C.rows(); ++a) {
    for (int b = 0; b < C.cols(); ++b) {
      const double d = std::sqrt(C(a, a) * C(b, b));
      // Clamped: near a null direction C is PSD only to rounding.
      R(a, b) = d > 0.0 ? std::clamp(C(a, b) / d, -1.0, 1.0) : 0.0;
    }
  }
  return R;
}

bool RemainingStep(const InformationSums& sums, const CovarianceEstimate& estimate, double* lambda,
                   double* max_share) {
  *lambda = *max_share = std::nan("");
  const size_t p = estimate.params.size();
  if (!estimate.computed || p == 0 || !(estimate.s2_mm2 > 0.0) || sums.Jr.size() != P ||
      sums.H.rows() != P) {
    return false;
  }
  Eigen::VectorXd g(p);
  Eigen::MatrixXd H(p, p);
  for (size_t a = 0; a < p; ++a) {
    const int k = estimate.params[a];
    g[a] = sums.Jr[k] + (sums.Jpsi.size() == P ? sums.Jpsi[k] : 0.0);
    for (size_t b = 0; b < p; ++b) H(a, b) = sums.H(k, estimate.params[b]);
  }
  // H in unit columns (its scales span orders of magnitude: mm, deg, px), then Cholesky.
  const Eigen::VectorXd d = H.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (!(d.minCoeff() > 0.0)) return false;
  const Eigen::VectorXd inv = d.cwiseInverse();
  const Eigen::LLT<Eigen::MatrixXd> llt(inv.asDiagonal() * H * inv.asDiagonal());
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd delta = -(inv.asDiagonal() * llt.solve(inv.asDiagonal() * g));
  double share = 0.0;
  for (size_t a = 0; a < p; ++a) {
    const double sd = estimate.StdAt(estimate.Chosen(), a);
    if (!(sd > 0.0)) return false;
    share = std::max(share, std::abs(delta[a]) / sd);
  }
  // delta^T H delta = -g^T delta, over s^2: the length in C_ind = s^2 H^-1's metric.
  *lambda = std::sqrt(std::max(0.0, -g.dot(delta)) / estimate.s2_mm2);
  *max_share = share;
  return std::isfinite(*lambda) && std::isfinite(share);
}

}  // namespace lpcal
