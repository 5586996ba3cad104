#include "solver/compressed_cost.h"

#include <glog/logging.h>

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace lpcal {

namespace {

// Per-thread work space (Ceres evaluates blocks on its own threads, one block per thread at
// a time): the inner residuals and Jacobians, A, its column norms and its factor F.
struct Workspace {
  std::vector<double> r;
  std::vector<std::vector<double>> j;
  Eigen::MatrixXd a, f;
  Eigen::VectorXd scale;
};

Workspace& ThreadWorkspace() {
  thread_local Workspace w;
  return w;
}

}  // namespace

CompressedCost::CompressedCost(ceres::CostFunction* inner,
                               const std::vector<std::vector<int>>& held)
    : inner_(inner) {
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
  set_num_residuals(m_ + 1);
}

bool CompressedCost::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const int n = inner_->num_residuals();
  const int rows = m_ + 1;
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
  // The inner Jacobian of every block with an active column (needed for A whether or not
  // Ceres asks for that block), row-major n x size.
  w.j.resize(sizes.size());
  std::vector<double*> inner_j(sizes.size(), nullptr);
  for (size_t b = 0; b < sizes.size(); ++b) {
    if (active_[b].empty()) continue;
    w.j[b].resize(static_cast<size_t>(n) * sizes[b]);
    inner_j[b] = w.j[b].data();
  }
  if (!inner_->Evaluate(parameters, w.r.data(), inner_j.data())) return false;
  // A = [J_m | r] (column-major n x rows).
  w.a.resize(n, rows);
  int col = 0;
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int c : active_[b]) {
      const double* src = w.j[b].data() + c;
      double* dst = w.a.col(col++).data();
      for (int i = 0; i < n; ++i) dst[i] = src[static_cast<size_t>(i) * sizes[b]];
    }
  }
  std::copy(w.r.begin(), w.r.end(), w.a.col(m_).data());
  // Unit columns first (S = diag(|A_j|)), F = R S from the QR of A S^-1 (the header).
  w.scale.resize(rows);
  for (int c = 0; c < rows; ++c) {
    const double norm = w.a.col(c).norm();
    w.scale[c] = norm > 0.0 ? norm : 1.0;
    w.a.col(c) /= w.scale[c];
  }
  Eigen::MatrixXd& f = w.f;
  f.setZero(rows, rows);  // fewer points than rows: zero rows below
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(w.a);
  const int k = std::min(n, rows);
  f.topRows(k) = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  f *= w.scale.asDiagonal();
  if (!f.allFinite()) return false;
  for (int i = 0; i < rows; ++i) residuals[i] = f(i, m_);
  col = 0;
  for (size_t b = 0; b < sizes.size(); ++b) {
    if (jacobians[b] == nullptr) {
      col += static_cast<int>(active_[b].size());
      continue;
    }
    double* jb = jacobians[b];
    std::fill(jb, jb + static_cast<size_t>(rows) * sizes[b], 0.0);
    for (int c : active_[b]) {
      for (int i = 0; i < rows; ++i) jb[static_cast<size_t>(i) * sizes[b] + c] = f(i, col);
      ++col;
    }
  }
  return true;
}

}  // namespace lpcal
