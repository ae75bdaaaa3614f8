// `laplacian`: the seed's shape change. Minimises
//   |L p' - δ|² + stay² |p' - p_R|² + Σ_pairs w² |p'_v - u|² + Σ_base w_b² |p'_v - u|²
// with δ = L p_F, so R keeps F's Laplacian coordinates ("R has normal face shape"), and the
// small `stay` term holds still what no constraint reaches (and keeps the system regular).
// L is normalised (rows sum to 0, diagonal 1), so every weight is dimensionless.
// Precompute: L, Lᵀδ and the symbolic factorisation of LᵀL + diag. Solve: refactor values only.
#include <Eigen/SparseCore>
#include <cmath>
#include <stdexcept>

#include "mimic/registry.hpp"
#include "shifted_cholesky.hpp"

namespace mimic {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// Row-normalised Laplacian: uniform (graph) or cotangent weights (negative ones clamped to 0,
// as obtuse triangles make them, which would break positive semi-definiteness).
SpMat normalised_laplacian(const Mesh& F, bool cotan) {
  const auto& m = F.openmesh();
  const int n = F.n_vertices();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(7 * n);
  for (auto vh : m.vertices()) {
    const int i = vh.idx();
    std::vector<std::pair<int, double>> w;
    double sum = 0;
    for (auto heh : vh.outgoing_halfedges()) {
      double wij = 1.0;
      if (cotan) {
        wij = 0;
        for (auto h : {heh, heh.opp()}) {
          if (h.is_boundary()) continue;
          const auto a = m.point(h.from()), b = m.point(h.to()), c = m.point(h.next().to());
          const auto u = a - c, v = b - c;
          const double s = OpenMesh::cross(u, v).norm();
          if (s > 1e-20) wij += 0.5 * OpenMesh::dot(u, v) / s;
        }
        wij = std::max(wij, 0.0);
      }
      w.emplace_back(heh.to().idx(), wij);
      sum += wij;
    }
    t.emplace_back(i, i, 1.0);
    if (sum > 0)
      for (auto [j, wij] : w) t.emplace_back(i, j, -wij / sum);
  }
  SpMat L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

class Laplacian final : public Deformation {
 public:
  explicit Laplacian(const Params& p)
      : w_(p.get_double("weight")),
        wb_(p.get_double("base_weight")),
        stay_(p.get_double("stay")),
        cotan_(p.get_string("weights") == "cotan") {
    if (w_ < 0 || wb_ < 0 || stay_ < 0) throw InputError("laplacian: weights must not be negative");
  }

  void precompute(const Mesh& F) override {
    const SpMat L = normalised_laplacian(F, cotan_);
    const Points PF = F.positions();
    Ltdelta_ = L.transpose() * (L * Eigen::MatrixXd(PF));
    SpMat I(F.n_vertices(), F.n_vertices());
    I.setIdentity();
    // The identity puts every diagonal entry into the pattern, so changing constraint sets
    // change values only and the symbolic analysis stays valid.
    system_.analyse(SpMat(L.transpose() * L) + 0.0 * I);
  }

  Points solve(const Mesh& R, const std::vector<Constraint>& pairs, const std::vector<Constraint>& base,
               const IterationContext&) override {
    const Points P = R.positions();
    if (pairs.empty() && base.empty()) return P;
    const SoftTerms soft = soft_terms(P, pairs, w_, base, wb_, stay_);
    system_.factorize(soft.diag, "laplacian");
    return system_.solve(Ltdelta_ + soft.rhs);
  }

 private:
  double w_, wb_, stay_;
  bool cotan_;
  Eigen::MatrixXd Ltdelta_;
  ShiftedCholesky system_;  // LᵀL + the soft terms' diagonal
};

}  // namespace

StrategyInfo<Deformation> laplacian_info() {
  return {"laplacian",
          "the seed's Laplacian deformation: keep F's Laplacian coordinates, soft constraints, "
          "sparse Cholesky (pattern analysed once)",
          {{"weight", ParamType::Double, "1", "w: weight of each pair constraint against the normalised Laplacian"},
           {"base_weight", ParamType::Double, "1", "weight of each base-point constraint"},
           {"stay", ParamType::Double, "0.01",
            "weight pulling every vertex toward where it is now; holds regions T does not see"},
           {"weights", ParamType::Choice, "uniform", "Laplacian weights", {"uniform", "cotan"}}},
          [](const Params& p) { return std::make_unique<Laplacian>(p); }};
}

}  // namespace mimic
