#pragma once
// The system of a quadratic deformation with soft constraints: a fixed sparse symmetric matrix
// A (the energy's) plus a diagonal that changes with every constraint set. The pattern is
// analysed once; each factorisation writes A's diagonal plus the new one into the values and
// refactors those only (CHOLMOD, supernodal).
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mimic {

class ShiftedCholesky {
 public:
  using SpMat = Eigen::SparseMatrix<double>;

  // A: n x n, symmetric positive semi-definite, every diagonal entry in its pattern (add 0 * I
  // where one may be missing).
  void analyse(SpMat A) {
    A_ = std::move(A);
    A_.makeCompressed();
    const int n = static_cast<int>(A_.rows());
    diag_idx_.assign(n, -1);
    for (int c = 0; c < A_.outerSize(); ++c)
      for (SpMat::InnerIterator it(A_, c); it; ++it)
        if (it.row() == c) diag_idx_[c] = static_cast<int>(&it.valueRef() - A_.valuePtr());
    base_diag_.resize(n);
    for (int i = 0; i < n; ++i) {
      if (diag_idx_[i] < 0) throw std::logic_error("ShiftedCholesky: a diagonal entry is missing from the pattern");
      base_diag_[i] = A_.valuePtr()[diag_idx_[i]];
    }
    solver_.analyzePattern(A_);
  }

  // Factors A + diag(shift) (#n). `who` names the strategy in the error.
  void factorize(const Eigen::VectorXd& shift, const std::string& who) {
    for (int i = 0; i < static_cast<int>(diag_idx_.size()); ++i) A_.valuePtr()[diag_idx_[i]] = base_diag_[i] + shift[i];
    solver_.factorize(A_);
    if (solver_.info() != Eigen::Success)
      throw std::runtime_error(who + ": the system is singular (raise 'stay' or add constraints)");
  }

  // (A + diag(shift))^-1 rhs, for the last factorisation; rhs is n by any.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const { return solver_.solve(rhs); }

 private:
  SpMat A_;
  Eigen::VectorXd base_diag_;
  std::vector<int> diag_idx_;  // where each diagonal entry sits in A_'s values
  Eigen::CholmodSupernodalLLT<SpMat> solver_;
};

}  // namespace mimic
