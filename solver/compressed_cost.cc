#include "solver/compressed_cost.h"

#include <glog/logging.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "model/parameters.h"
#include "solver/triangular_factor.h"

namespace lpcal {

namespace {

// A column of A: its entries at data[i * stride], i = 0 .. n-1.
struct Source {
  const double* data;
  int stride;
};

// Per-thread work space (Ceres evaluates blocks on its own threads, one block per thread at
// a time): the inner residuals and Jacobians (or the twist form's), one row of A, A's column
// norms and the factor.
struct Workspace {
  std::vector<double> r, twist;
  std::vector<std::vector<double>> j;
  Eigen::Matrix<double, ProfileCost::kTwistSize, 2 * kPoseSize, Eigen::RowMajor> map;
  std::vector<Source> sources;
  std::vector<double> row, inv_norm;
  Eigen::VectorXd norm;
  TriangularFactor factor;
};

Workspace& ThreadWorkspace() {
  thread_local Workspace w;
  return w;
}

}  // namespace

CompressedCost::CompressedCost(ceres::CostFunction* inner,
                               const std::vector<std::vector<int>>& held)
    : inner_(inner), profile_(dynamic_cast<const ProfileCost*>(inner)) {
  const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
  CHECK_EQ(held.size(), sizes.size());
  active_.resize(sizes.size());
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int c = 0; c < sizes[b]; ++c) {
      if (std::find(held[b].begin(), held[b].end(), c) == held[b].end()) {
        active_[b].push_back(c);
      }
    }
    m_ += static_cast<int>(active_[b].size());
  }
  *mutable_parameter_block_sizes() = sizes;
  if (profile_ != nullptr) {
    CHECK_EQ(sizes.size(), 3u);
    const int pose_columns = static_cast<int>(active_[1].size() + active_[2].size());
    if (pose_columns > ProfileCost::kTwistSize) {
      twist_ = true;
      factored_ = static_cast<int>(active_[0].size()) + ProfileCost::kTwistSize;
    }
  }
  if (!twist_) factored_ = m_;
  set_num_residuals(factored_ + 1);
}

bool CompressedCost::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const int n = inner_->num_residuals();
  const int rows = factored_ + 1;
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  Workspace& w = ThreadWorkspace();
  w.r.resize(n);
  bool want_j = false;
  if (jacobians != nullptr) {
    for (size_t b = 0; b < sizes.size(); ++b) want_j |= jacobians[b] != nullptr;
  }
  if (!want_j) {
    if (!inner_->Evaluate(parameters, w.r.data(), nullptr)) return false;
    double sum_sq = 0.0;
    for (double r : w.r) sum_sq += r * r;
    residuals[0] = std::sqrt(sum_sq);
    std::fill(residuals + 1, residuals + rows, 0.0);
    return true;
  }
  // The columns factored: A = [J_m | r], or in the twist form [J_intr,active | G | r].
  std::vector<Source>& src = w.sources;
  src.resize(rows);
  w.j.resize(sizes.size());
  if (twist_) {
    double* j_intr = nullptr;
    if (!active_[0].empty()) {
      w.j[0].resize(static_cast<size_t>(n) * sizes[0]);
      j_intr = w.j[0].data();
    }
    w.twist.resize(static_cast<size_t>(n) * ProfileCost::kTwistSize);
    if (!profile_->EvaluateTwist(parameters, w.r.data(), j_intr, w.twist.data(), w.map.data())) {
      return false;
    }
    int col = 0;
    for (int c : active_[0]) src[col++] = {j_intr + c, sizes[0]};
    for (int t = 0; t < ProfileCost::kTwistSize; ++t) {
      src[col++] = {w.twist.data() + t, ProfileCost::kTwistSize};
    }
  } else {
    // The inner Jacobian of every block with an active column (needed for A whether or not
    // Ceres asks for that block), row-major n x size.
    std::vector<double*> inner_j(sizes.size(), nullptr);
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (active_[b].empty()) continue;
      w.j[b].resize(static_cast<size_t>(n) * sizes[b]);
      inner_j[b] = w.j[b].data();
    }
    if (!inner_->Evaluate(parameters, w.r.data(), inner_j.data())) return false;
    int col = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      for (int c : active_[b]) src[col++] = {w.j[b].data() + c, sizes[b]};
    }
  }
  src[rows - 1] = {w.r.data(), 1};
  // Unit columns first (S = diag(|A_j|)), F = R S from the QR of A S^-1 (the header).
  w.norm.setZero(rows);
  for (int c = 0; c < rows; ++c) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double a = src[c].data[static_cast<size_t>(i) * src[c].stride];
      sum += a * a;
    }
    w.norm[c] = sum > 0.0 ? std::sqrt(sum) : 1.0;
  }
  w.inv_norm.resize(rows);
  for (int c = 0; c < rows; ++c) w.inv_norm[c] = 1.0 / w.norm[c];
  w.row.resize(rows);
  w.factor.Reset(rows);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < rows; ++c) w.row[c] = src[c].data[static_cast<size_t>(i) * src[c].stride];
    w.factor.AddRow(w.row.data(), w.inv_norm.data());
  }
  const Eigen::MatrixXd f = w.factor.R() * w.norm.asDiagonal();
  if (!f.allFinite()) return false;
  for (int i = 0; i < rows; ++i) residuals[i] = f(i, rows - 1);
  // Ceres' Jacobian: F's columns (twist form: the pose columns F_G T).
  Eigen::MatrixXd pose;  // rows x 12, twist form
  if (twist_) pose = f.middleCols(active_[0].size(), ProfileCost::kTwistSize) * w.map;
  int col = 0;  // F's column of the next active column factored directly
  for (size_t b = 0; b < sizes.size(); ++b) {
    const bool via_twist = twist_ && b > 0;
    double* jb = jacobians[b];
    if (jb != nullptr) std::fill(jb, jb + static_cast<size_t>(rows) * sizes[b], 0.0);
    for (int c : active_[b]) {
      const int fc = via_twist ? -1 : col++;
      if (jb == nullptr) continue;
      for (int i = 0; i < rows; ++i) {
        jb[static_cast<size_t>(i) * sizes[b] + c] =
            via_twist ? pose(i, (b - 1) * kPoseSize + c) : f(i, fc);
      }
    }
  }
  if (slot_ != nullptr) WriteSlot(parameters, residuals, jacobians);
  return true;
}

std::vector<int> CompressedCost::ActiveParams() const {
  constexpr int kOffsets[3] = {kIntrinsicOffset, kHandEyeOffset, kPlateOffset};
  std::vector<int> params;
  for (size_t b = 0; b < active_.size() && b < 3; ++b) {
    for (int c : active_[b]) params.push_back(kOffsets[b] + c);
  }
  return params;
}

void CompressedCost::WriteSlot(double const* const* parameters, const double* residuals,
                               double** jacobians) const {
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  const int rows = factored_ + 1;
  const int k = m_ + 1;
  // A = [J~_m | r~] (rows x k), the columns in the blocks' order; then A^T A.
  Eigen::MatrixXd a(rows, k);
  int col = 0;
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int c : active_[b]) {
      for (int i = 0; i < rows; ++i) {
        a(i, col) =
            jacobians[b] != nullptr ? jacobians[b][static_cast<size_t>(i) * sizes[b] + c] : 0.0;
      }
      ++col;
    }
  }
  for (int i = 0; i < rows; ++i) a(i, m_) = residuals[i];
  const Eigen::MatrixXd g = a.transpose() * a;
  slot_->gram.resize(PackedSize(k));
  for (int i = 0; i < k; ++i) {
    for (int j = i; j < k; ++j) slot_->gram[PackedIndex(i, j, k)] = g(i, j);
  }
  constexpr int kOffsets[3] = {kIntrinsicOffset, kHandEyeOffset, kPlateOffset};
  for (size_t b = 0; b < sizes.size() && b < 3; ++b) {
    for (int c = 0; c < sizes[b]; ++c) slot_->at[kOffsets[b] + c] = parameters[b][c];
  }
  slot_->points = inner_->num_residuals();
  slot_->set = true;
}

}  // namespace lpcal
