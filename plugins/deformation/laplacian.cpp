// `laplacian`: the seed's shape change. Minimises
//   |L p' - δ|² + stay² |p' - p_R|² + Σ_pairs w² |p'_v - u|² + Σ_base w_b² |p'_v - u|²
// with δ = L p_F, so R keeps F's Laplacian coordinates ("R has normal face shape"), and the
// small `stay` term holds still what no constraint reaches (and keeps the system regular).
// L is normalised (rows sum to 0, diagonal 1), so every weight is dimensionless; each is set for
// the edge of SchedulerOptions::edge_unit and scaled by the square of IterationContext::edge_ratio.
// Precompute: L, Lᵀδ and the symbolic factorisation of LᵀL + diag. Solve: refactor values only.
// With unmatched=hold every vertex carries the pair weight w, a vertex without a pair toward
// where it is now: the system's diagonal then changes only with the set of base points, so one
// factorisation serves every iteration (and every frame of a video), and a solve is three
// back-substitutions. The base points' warm start (no pairs) has its own system, with only
// `stay` on the unpaired vertices: it carries the largest motion, which a held mesh would
// resist (factored in the iterations' memory on the first run, in its own from the second). With `rest` the warm start's `stay` pulls toward F instead, and the iterations hold
// an unpaired vertex where the warm start put it: a video's frame then does not inherit the
// last frame's shape, so nothing drifts over the frames. With `free` (the seed's) only paired vertices carry w, and each new pair set
// refactors the values.
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mimic/strategy/registry.hpp"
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

// LᵀL, with every diagonal entry in its pattern (L: square). Column j is the sum over the rows i
// that L's column j touches of L_ij times row i; one column at a time, into a dense accumulator.
// Eigen's general sparse product took 4 times as long at 9.4k vertices and 7 times at 148k.
SpMat gram(const SpMat& L) {
  const SpMat Lt = L.transpose();  // column i is L's row i
  const Eigen::Index n = L.cols();
  std::vector<int> outer(n + 1, 0), inner, rows;
  std::vector<double> values, sum(n, 0.0);
  std::vector<Eigen::Index> seen(n, -1);  // the column that last touched each row
  for (Eigen::Index j = 0; j < n; ++j) {
    rows.assign(1, static_cast<int>(j));
    seen[j] = j, sum[j] = 0.0;
    for (SpMat::InnerIterator a(L, j); a; ++a)
      for (SpMat::InnerIterator b(Lt, a.row()); b; ++b) {
        const auto k = b.row();
        if (seen[k] != j) seen[k] = j, sum[k] = 0.0, rows.push_back(static_cast<int>(k));
        sum[k] += a.value() * b.value();
      }
    std::sort(rows.begin(), rows.end());
    for (int k : rows) inner.push_back(k), values.push_back(sum[k]);
    outer[j + 1] = static_cast<int>(inner.size());
  }
  SpMat G(n, n);
  G.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), G.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), G.innerIndexPtr());
  std::copy(values.begin(), values.end(), G.valuePtr());
  return G;
}

class Laplacian final : public Deformation {
 public:
  explicit Laplacian(const Params& p)
      : w_(p.get_double("weight")),
        wb_(p.get_double("base_weight")),
        stay_(p.get_double("stay")),
        cotan_(p.get_string("weights") == "cotan"),
        hold_(p.get_string("unmatched") != "free"),
        to_rest_(p.get_string("unmatched") == "rest") {
    if (w_ < 0 || wb_ < 0 || stay_ < 0) throw InputError("laplacian: weights must not be negative");
  }

  void precompute(const Mesh& F) override {
    const SpMat L = normalised_laplacian(F, cotan_);
    const Points PF = F.positions();
    rest_ = PF;
    Ltdelta_ = L.transpose() * (L * Eigen::MatrixXd(PF));
    // Every diagonal entry is in the pattern, so changing constraint sets change values only
    // and the symbolic analysis stays valid.
    const SpMat LtL = gram(L);
    // The two systems share a pattern, and so one analysis (the ordering is most of its cost).
    system_.analyse(LtL);
    if (hold_) warm_.analyse_like(system_, LtL);
    warm_result_.resize(0, 3);
    warm_starts_ = 0;
  }

  Points solve(const Mesh& R, const std::vector<Constraint>& pairs, const std::vector<Constraint>& base,
               const IterationContext& ctx) override {
    const Points P = R.positions();
    if (pairs.empty() && base.empty()) return P;
    // The normalised Laplacian of a smooth shape change falls with the square of the edge
    // length, and so its energy per vertex with the fourth power, while a positional term's
    // does not: the weights, as the square of the edge ratio, keep the two in balance.
    const double s = ctx.edge_ratio * ctx.edge_ratio, w = s * w_, wb = s * wb_, stay = s * stay_;
    if (hold_ && pairs.empty()) {
      // The base points' warm start: only `stay` on the other vertices, toward where they are
      // (hold) or toward F (rest, so that a video's frame does not remember the last one).
      const SoftTerms soft = soft_terms(to_rest_ ? rest_ : P, {}, w, base, wb, stay);
      // The iterations' system: every vertex has one pair or is held, so its diagonal is known
      // now (made the same way, to the bit, so that the first iteration finds it factored).
      // A still needs the warm start's system once: it is factored in the iterations' factor,
      // solved, and the iterations' system factored over it. The first touch of a factor's new
      // memory is dear on this machine (232 MB at 148k vertices: 2.0 s for a first
      // factorisation, 1.1 s for one in place). A second run (a video's next frame) gives the
      // warm start a factor of its own, kept from then on. Factored side by side on the two
      // cores instead, the two took longer (55-72 against 48-55 ms at 9.4k vertices).
      Points out;
      if (++warm_starts_ == 1) {
        system_.factorize(soft.diag, "laplacian");
        out = system_.solve(Ltdelta_ + soft.rhs);
      } else {
        warm_.factorize(soft.diag, "laplacian");
        out = warm_.solve(Ltdelta_ + soft.rhs);
      }
      system_.factorize(soft_terms(P, held(P, {}), w, base, wb, stay).diag, "laplacian");
      if (to_rest_) warm_result_ = out;
      return out;
    }
    // With rest, a vertex without a pair is held where the warm start put it (toward F when
    // there was none): the base points' motion stays where the depth says nothing.
    const Points& anchor = !to_rest_ ? P : warm_result_.rows() == P.rows() ? warm_result_ : rest_;
    const SoftTerms soft = soft_terms(P, hold_ ? held(anchor, pairs) : pairs, w, base, wb, stay);
    if (ctx.k == ctx.K) warm_result_.resize(0, 3);  // the run ends: the next starts afresh
    system_.factorize(soft.diag, "laplacian");
    return system_.solve(Ltdelta_ + soft.rhs);
  }

 private:
  double w_, wb_, stay_;
  bool cotan_, hold_, to_rest_;
  Points rest_;  // F's positions
  Points warm_result_;  // with rest, this run's warm start; empty when there was none
  Eigen::MatrixXd Ltdelta_;
  ShiftedCholesky system_;  // LᵀL + the soft terms' diagonal
  ShiftedCholesky warm_;    // the same for the warm start, with unmatched=hold or rest, from the second run on
  int warm_starts_ = 0;     // since precompute

  // `pairs` (at most one per vertex, as the scheduler gives them) plus, for every vertex
  // without one, a constraint of the same weight toward its row of `P`.
  static std::vector<Constraint> held(const Points& P, const std::vector<Constraint>& pairs) {
    std::vector<Constraint> out = pairs;
    std::vector<char> has(P.rows(), 0);
    for (const Constraint& c : pairs) {
      if (has[c.vertex] || c.weight != 1.0)
        throw std::logic_error("laplacian: unmatched=hold needs one pair of weight 1 per vertex");
      has[c.vertex] = 1;
    }
    for (int v = 0; v < P.rows(); ++v)
      if (!has[v]) out.push_back({v, Vec3(P.row(v).transpose()), 1.0});
    return out;
  }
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
           {"weights", ParamType::Choice, "uniform", "Laplacian weights", {"uniform", "cotan"}},
           {"unmatched", ParamType::Choice, "free",
            "free: vertices without a pair feel only 'stay'; hold: they are held where they are with "
            "weight w, which fixes the system (factored once per run, not per iteration); rest: the warm "
            "start's 'stay' pulls toward F, and they are then held where the warm start put them (no drift "
            "when every frame of a video starts from the last)",
            {"free", "hold", "rest"}}},
          [](const Params& p) { return std::make_unique<Laplacian>(p); }};
}

}  // namespace mimic
