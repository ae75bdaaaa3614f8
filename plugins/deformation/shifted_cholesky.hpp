#pragma once
// The system of a quadratic deformation with soft constraints: a fixed sparse symmetric matrix
// A (the energy's) plus a diagonal that changes with every constraint set. The pattern is
// analysed once (and two systems of one pattern share that analysis: analyse_like); each
// factorisation writes A's diagonal plus the new one into the values and refactors those only
// (CHOLMOD, supernodal, called directly: Eigen's wrapper cannot share a symbolic factor).
#include <dlfcn.h>
#include <omp.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mimic {

// CHOLMOD's supernodal factorisation opens an OpenMP parallel region for every supernode (about
// 5000 on a face mesh of 10k vertices), with or without threads to run it on; each costs a
// futex call, and waking a team on 2 busy cores costs more. That was a third of a
// factorisation's time. While one of these lives, parallel regions on this thread run inline.
// libgomp keeps the setting per thread, so the guards count per thread: nested ones restore it
// when the outermost ends.
class SerialOpenMP {
 public:
  SerialOpenMP() {
    if (depth()++ == 0) saved() = omp_get_max_active_levels(), omp_set_max_active_levels(0);
  }
  ~SerialOpenMP() {
    if (--depth() == 0) omp_set_max_active_levels(saved());
  }
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

 private:
  static int& depth() { thread_local int n = 0; return n; }
  static int& saved() { thread_local int levels = 1; return levels; }
};

// mimic runs OpenBLAS on one thread (cli/main.cpp: a face mesh's BLAS calls are small, and idle
// BLAS threads spun between them). A large factorisation's are not: while one of these lives,
// OpenBLAS runs on kThreads, a fixed number whatever --threads says, since a factor's last bits
// depend on how many threads its BLAS split the work into (148k vertices: the warm start's two
// factorisations 1.7 s on two threads, 2.2-3.0 s on one). Nothing changes where the user set
// OPENBLAS_NUM_THREADS, or under another BLAS.
class BlasThreads {
 public:
  static constexpr int kThreads = 2;
  BlasThreads() {
    if (std::getenv("OPENBLAS_NUM_THREADS")) return;
    set_ = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    auto get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    if (!set_ || !get) {
      set_ = nullptr;
      return;
    }
    saved_ = get();
    set_(kThreads);
  }
  ~BlasThreads() {
    if (set_) set_(saved_);
  }
  BlasThreads(const BlasThreads&) = delete;
  BlasThreads& operator=(const BlasThreads&) = delete;

 private:
  void (*set_)(int) = nullptr;
  int saved_ = 1;
};

class ShiftedCholesky {
 public:
  using SpMat = Eigen::SparseMatrix<double>;

  ShiftedCholesky() {
    cholmod_start(&common_);
    common_.final_asis = 1;  // as Eigen's CholmodSupernodalLLT
    common_.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~ShiftedCholesky() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  ShiftedCholesky(const ShiftedCholesky&) = delete;
  ShiftedCholesky& operator=(const ShiftedCholesky&) = delete;

  // A: n x n, symmetric positive semi-definite, every diagonal entry in its pattern (add 0 * I
  // where one may be missing). The fill-reducing ordering is AMD's (METIS' for the largest
  // systems), or `ordering` (a permutation of 0..n-1) when given.
  void analyse(SpMat A, const std::vector<int>* ordering = nullptr) {
    set_matrix(std::move(A));
    const SerialOpenMP serial;
    cholmod_sparse view = Eigen::viewAsCholmod(std::as_const(A_).selfadjointView<Eigen::Lower>());
    if (ordering) {
      if (static_cast<Eigen::Index>(ordering->size()) != A_.rows())
        throw std::logic_error("ShiftedCholesky: the ordering must have one entry per row");
      common_.nmethods = 1;
      common_.method[0].ordering = CHOLMOD_GIVEN;
      factor_ = cholmod_analyze_p(&view, const_cast<int*>(ordering->data()), nullptr, 0, &common_);
    } else {
      // One ordering, not CHOLMOD's default (AMD, then METIS too where AMD's needs many flops
      // per entry of the factor, and the better of the two). On mesh energies METIS' ordering
      // costs more than the flops it saves, up to a few hundred thousand vertices: at 148k (LᵀL
      // of the shared faces, subdivided) AMD's analysis took 0.2 s and a factorisation 1.9 s,
      // METIS' 1.4-1.8 s and 1.4 s. At 592k the two are about even in time (1.3 + 13 s against
      // 8 + 10 s), but AMD's factor takes 1 GB to METIS' 0.7: from kMetisFrom rows, METIS.
      common_.nmethods = 1;
      common_.method[0].ordering = A_.rows() >= kMetisFrom ? CHOLMOD_METIS : CHOLMOD_AMD;
      factor_ = cholmod_analyze(&view, &common_);
    }
    if (!factor_) throw std::runtime_error("ShiftedCholesky: CHOLMOD's analysis failed (out of memory?)");
  }

  // The analysis of `other` (which must not be factored yet), for a matrix of the same pattern:
  // the symbolic factor is copied, not computed again (the ordering is most of a large
  // analysis' cost). A: as for analyse, with other's pattern.
  void analyse_like(const ShiftedCholesky& other, SpMat A) {
    if (!other.factor_ || other.factored_ || other.factor_->xtype != CHOLMOD_PATTERN)
      throw std::logic_error("ShiftedCholesky::analyse_like: the other must be analysed and not factored");
    set_matrix(std::move(A));
    if (A_.rows() != other.A_.rows() || A_.nonZeros() != other.A_.nonZeros() ||
        !std::equal(A_.outerIndexPtr(), A_.outerIndexPtr() + A_.outerSize() + 1, other.A_.outerIndexPtr()) ||
        !std::equal(A_.innerIndexPtr(), A_.innerIndexPtr() + A_.nonZeros(), other.A_.innerIndexPtr()))
      throw std::logic_error("ShiftedCholesky::analyse_like: the patterns differ");
    factor_ = cholmod_copy_factor(other.factor_, &common_);
    if (!factor_) throw std::runtime_error("ShiftedCholesky: copying CHOLMOD's analysis failed (out of memory?)");
  }

  // Factors A + diag(shift) (#n). `who` names the strategy in the error.
  // The same shift as the last factorisation is not factored again: a formulation whose
  // weights stay fixed (see `laplacian`'s unmatched=hold) pays one factorisation per run.
  void factorize(const Eigen::VectorXd& shift, const std::string& who) {
    if (!factor_) throw std::logic_error("ShiftedCholesky: factorize before analyse");
    if (factored_ && shift.size() == last_shift_.size() && shift == last_shift_) return;
    factored_ = false;
    for (int i = 0; i < static_cast<int>(diag_idx_.size()); ++i) A_.valuePtr()[diag_idx_[i]] = base_diag_[i] + shift[i];
    const SerialOpenMP serial;
    std::optional<BlasThreads> blas;
    if (A_.rows() >= kBlasThreadsFrom) blas.emplace();
    cholmod_sparse view = Eigen::viewAsCholmod(std::as_const(A_).selfadjointView<Eigen::Lower>());
    double beta[2] = {0.0, 0.0};
    cholmod_factorize_p(&view, beta, nullptr, 0, factor_, &common_);
    if (factor_->minor != factor_->n)
      throw std::runtime_error(who + ": the system is singular (raise 'stay' or add constraints)");
    last_shift_ = shift;
    factored_ = true;
  }

  // (A + diag(shift))^-1 rhs, for the last factorisation; rhs is n by any.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const {
    if (!factored_) throw std::logic_error("ShiftedCholesky: solve before factorize");
    const SerialOpenMP serial;
    Eigen::MatrixXd b = rhs;
    cholmod_dense view = Eigen::viewAsCholmod(b);
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, factor_, &view, &common_);
    if (!x) throw std::runtime_error("ShiftedCholesky: CHOLMOD's solve failed (out of memory?)");
    Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), rhs.rows(), rhs.cols());
    cholmod_free_dense(&x, &common_);
    return out;
  }

 private:
  void set_matrix(SpMat A) {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    factored_ = false;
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
  }

  static constexpr Eigen::Index kMetisFrom = 300000;  // rows
  // Rows from which a factorisation runs its BLAS on BlasThreads::kThreads (37k vertices: 273-283
  // against 305-449 ms, about even; 148k: 1.7 against 2.2-3.0 s).
  static constexpr Eigen::Index kBlasThreadsFrom = 100000;
  SpMat A_;
  Eigen::VectorXd base_diag_;
  std::vector<int> diag_idx_;  // where each diagonal entry sits in A_'s values
  Eigen::VectorXd last_shift_;  // the shift of the factorisation in factor_, if factored_
  bool factored_ = false;
  mutable cholmod_common common_;  // CHOLMOD's workspace and settings, one per system (solve writes it)
  cholmod_factor* factor_ = nullptr;
};

}  // namespace mimic
