#pragma once
// The system of a quadratic deformation with soft constraints: a fixed sparse symmetric matrix
// A (the energy's) plus a diagonal that changes with every constraint set. The pattern is
// analysed once; each factorisation writes A's diagonal plus the new one into the values and
// refactors those only (CHOLMOD, supernodal).
#include <omp.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mimic {

// CHOLMOD's supernodal factorisation opens an OpenMP parallel region for every supernode (about
// 5000 on a face mesh of 10k vertices), with or without threads to run it on; each costs a
// futex call, and waking a team on 2 busy cores costs more. That was a third of a
// factorisation's time. While one of these lives, parallel regions run inline. The setting is
// the process's (libgomp keeps one), so the guards count: two threads factoring at once (see
// `laplacian`) restore it only when the last one ends.
class SerialOpenMP {
 public:
  SerialOpenMP() {
    const std::lock_guard<std::mutex> lock(mutex());
    if (count()++ == 0) saved() = omp_get_max_active_levels(), omp_set_max_active_levels(0);
  }
  ~SerialOpenMP() {
    const std::lock_guard<std::mutex> lock(mutex());
    if (--count() == 0) omp_set_max_active_levels(saved());
  }
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

 private:
  static std::mutex& mutex() { static std::mutex m; return m; }
  static int& count() { static int n = 0; return n; }
  static int& saved() { static int levels = 1; return levels; }
};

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
    const SerialOpenMP serial;
    solver_.analyzePattern(A_);
    factored_ = false;
  }

  // Factors A + diag(shift) (#n). `who` names the strategy in the error.
  // The same shift as the last factorisation is not factored again: a formulation whose
  // weights stay fixed (see `laplacian`'s unmatched=hold) pays one factorisation per run.
  void factorize(const Eigen::VectorXd& shift, const std::string& who) {
    if (factored_ && shift.size() == last_shift_.size() && shift == last_shift_) return;
    factored_ = false;
    for (int i = 0; i < static_cast<int>(diag_idx_.size()); ++i) A_.valuePtr()[diag_idx_[i]] = base_diag_[i] + shift[i];
    const SerialOpenMP serial;
    solver_.factorize(A_);
    if (solver_.info() != Eigen::Success)
      throw std::runtime_error(who + ": the system is singular (raise 'stay' or add constraints)");
    last_shift_ = shift;
    factored_ = true;
  }

  // (A + diag(shift))^-1 rhs, for the last factorisation; rhs is n by any.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const {
    const SerialOpenMP serial;
    return solver_.solve(rhs);
  }

 private:
  SpMat A_;
  Eigen::VectorXd base_diag_;
  std::vector<int> diag_idx_;  // where each diagonal entry sits in A_'s values
  Eigen::VectorXd last_shift_;  // the shift of the factorisation in solver_, if factored_
  bool factored_ = false;
  Eigen::CholmodSupernodalLLT<SpMat> solver_;
};

}  // namespace mimic
