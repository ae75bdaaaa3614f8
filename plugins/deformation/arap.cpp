// `arap`: as-rigid-as-possible surface deformation (Sorkine & Alexa 2007) with soft constraints.
// Minimises
//   ½ Σ_i Σ_{j∈N(i)} w_ij |(p'_i − p'_j) − R_i (p_i − p_j)|²
//     + Σ_pairs w² c |p'_v − u|² + Σ_base w_b² c |p'_v − u|² + stay² Σ_v |p'_v − p_R,v|²
// over the positions p' and one rotation R_i per vertex, with p the rest positions of F, p_R
// R's current positions, c = Constraint::weight and w_ij the cotangent weights. Unlike
// `laplacian`, which keeps F's Laplacian coordinates in F's orientation (so a turned region
// shears), ARAP lets every one-ring turn and only penalises stretch: a rigid motion costs nothing.
// Cotangent weights are dimensionless and every term is in length², so every weight is
// dimensionless and the same defaults hold in metres or millimetres. They are set for the edge of
// SchedulerOptions::edge_unit and scaled by IterationContext::edge_ratio.
//
// scale=global puts one scale s on the rest shape, p -> s p, solved with the positions: as
// similar as possible. ARAP holds F's edge lengths, and B's face is seldom A's size: a few
// per cent over a face of 150 mm is several mm of sliding along the skin where no base point
// holds it (forehead, chin, cheeks).
//
// Local/global iterations: the local step fits R_i to the current p' (a 3x3 polar
// decomposition per vertex), the global step solves the sparse system
//   (L + diag(W)) p' = b(R) + W u,   L the cotangent Laplacian, W the constraint + stay weights.
// The matrix depends on the constraint set, which changes between iterations, but not on the
// rotations: precompute analyses the pattern once; solve refactors the values once, then every
// local/global iteration is only a back-substitution. Each solve starts from R's current shape
// and the scheduler moves R a little per iteration, so a few local/global iterations suffice;
// one solve asked to turn the mesh far (30° at once) needs more to converge.
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mimic/strategy/registry.hpp"
#include "shifted_cholesky.hpp"

namespace mimic {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// The rotation nearest to M in the Frobenius sense (the rotational factor of its polar
// decomposition), reflections excluded: argmax_R tr(Rᵀ M) over det R = +1.
// Closed form: the right singular vectors come from the 3x3 eigen-solver on MᵀM (direct, no
// iteration), the left ones from M v / σ with Gram–Schmidt, the third of each as a cross product.
// The cross products make both frames right-handed, which is exactly the reflection fix of
// flipping the least singular direction. They also make it work for rank-2 M, the usual case
// here (a flat one-ring spans only a plane). About 2.5x faster than JacobiSVD here (3 against 7 ms
// per 10k matrices), agreeing with it to 1e-9; to 1e-6 where M is nearly rank 1, which leaves
// the turn about its one dominant direction ill-determined for any method.
Matrix3d nearest_rotation(const Matrix3d& M) {
  const double s = M.cwiseAbs().maxCoeff();
  if (!(s > 0) || !std::isfinite(s)) return Matrix3d::Identity();
  const Matrix3d Mn = M / s;  // the eigen-solver's thresholds want O(1) entries
  Eigen::SelfAdjointEigenSolver<Matrix3d> es;
  es.computeDirect(Mn.transpose() * Mn);  // eigenvalues ascending
  const Vector3d v1 = es.eigenvectors().col(2), v2 = es.eigenvectors().col(1);
  Vector3d u1 = Mn * v1, u2 = Mn * v2;
  const double n1 = u1.norm();
  if (n1 > 1e-12) {
    u1 /= n1;
    u2 -= u1.dot(u2) * u1;
    const double n2 = u2.norm();
    if (n2 > 1e-6 * n1) {
      u2 /= n2;
      Matrix3d U, V;
      U << u1, u2, u1.cross(u2);
      V << v1, v2, v1.cross(v2).normalized();
      return U * V.transpose();
    }
  }
  // Rank 1 (a needle of a one-ring): the rotation is not unique; any nearest one will do.
  Eigen::JacobiSVD<Matrix3d> svd(Mn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(2) *= -1;
  return U * svd.matrixV().transpose();
}

// ½(cot α + cot β) per edge, α and β the angles opposite it. Negative weights (the sum over an
// edge whose opposite angles add up to more than π) are clamped to 0: they would make L
// indefinite. Triangles of (near) zero area contribute nothing: their cotangents are unbounded
// and say nothing about the shape. Each cotangent is also capped, so that one sliver cannot
// dominate the system's conditioning.
double cot_weight(const TriMesh& m, TriMesh::HalfedgeHandle heh) {
  constexpr double kMaxCot = 1e3;  // an angle of about 0.06°
  double w = 0;
  for (auto h : {heh, m.opposite_halfedge_handle(heh)}) {
    if (m.is_boundary(h)) continue;
    const auto a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
    const auto c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    const auto u = a - c, v = b - c;
    const double cr = OpenMesh::cross(u, v).norm();
    if (!(cr > 1e-12 * u.norm() * v.norm())) continue;
    w += 0.5 * std::clamp(OpenMesh::dot(u, v) / cr, -kMaxCot, kMaxCot);
  }
  return std::max(w, 0.0);
}

class Arap final : public Deformation {
 public:
  explicit Arap(const Params& p)
      : w_(p.get_double("weight")),
        wb_(p.get_double("base_weight")),
        stay_(p.get_double("stay")),
        iterations_(p.get_int("iterations")),
        global_scale_(p.get_string("scale") == "global") {
    if (w_ < 0 || wb_ < 0 || stay_ < 0) throw InputError("arap: weights must not be negative");
    if (iterations_ < 1) throw InputError("arap: iterations must be at least 1");
  }

  void precompute(const Mesh& F) override {
    const auto& m = F.openmesh();
    const int n = F.n_vertices();
    rest_ = F.positions();
    // One-rings as CSR (neighbour, weight), for the local step and the right-hand side.
    start_.assign(n + 1, 0);
    rest_edges_ = 0;
    nbr_.clear();
    wgt_.clear();
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(7 * n);
    for (auto vh : m.vertices()) {
      const int i = vh.idx();
      double sum = 0;
      for (auto heh : m.voh_range(vh)) {
        const int j = m.to_vertex_handle(heh).idx();
        const double w = cot_weight(m, heh);
        nbr_.push_back(j);
        wgt_.push_back(w);
        sum += w;
        rest_edges_ += w * (rest_.row(i) - rest_.row(j)).squaredNorm();
        t.emplace_back(i, j, -w);  // kept even where w = 0: the pattern must not depend on values
      }
      t.emplace_back(i, i, sum);
      start_[i + 1] = static_cast<int>(nbr_.size());
    }
    SpMat A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    system_.analyse(std::move(A));
    rot_.resize(n);
    scale_ = 1.0;
  }

  Points solve(const Mesh& R, const std::vector<Constraint>& pairs, const std::vector<Constraint>& base,
               const IterationContext& ctx) override {
    const Points P = R.positions();
    if (pairs.empty() && base.empty()) return P;
    const int n = R.n_vertices();
    if (n != rest_.rows()) throw std::logic_error("arap: solve on a mesh other than the precomputed one");

    // The soft terms: fixed for this solve, so the matrix is factored once here. The cotangent
    // energy is the same at any density, a positional term's grows with the vertex count: the
    // weights, as the edge ratio, keep the two in balance.
    const double r = ctx.edge_ratio;
    const SoftTerms terms = soft_terms(P, pairs, r * w_, base, r * wb_, r * stay_);
    const Eigen::MatrixXd& soft = terms.rhs;
    system_.factorize(terms.diag, "arap");

    // Warm start from R's current shape: the first local step reads R's rotations off it, so a
    // run of solves continues where the last one left R rather than starting from F again.
    Eigen::MatrixXd X = P;
    // With scale=global the iterations (not the base points' warm start, whose few points would
    // set the face's size alone) also solve for the one scale s of the rest shape: for fixed
    // rotations x(s) = s A⁻¹b + A⁻¹c is linear in s, and the energy's optimum over s then has a
    // closed form (see joint_scale), one 6-column back-substitution instead of a 3-column one.
    const bool fit_scale = global_scale_ && !pairs.empty();
    Eigen::MatrixXd rhs(n, fit_scale ? 6 : 3);
    for (int it = 0; it < iterations_; ++it) {
      // Local: the best rotation per one-ring. Global: b_i = Σ_j w_ij g_ij (rotated_edges).
      // Each row on its own, so the threads cannot change a bit of the result.
#pragma omp parallel for schedule(static) if (n > 2048)
      for (int i = 0; i < n; ++i) {
        Matrix3d M = Matrix3d::Zero();
        const Vector3d xi = X.row(i).transpose(), pi = rest_.row(i).transpose();
        for (int k = start_[i]; k < start_[i + 1]; ++k) {
          const int j = nbr_[k];
          M += wgt_[k] * (xi - X.row(j).transpose()) * (pi - rest_.row(j).transpose()).transpose();
        }
        rot_[i] = nearest_rotation(M);
      }
#pragma omp parallel for schedule(static) if (n > 2048)
      for (int i = 0; i < n; ++i) {
        const Vector3d b = rotated_edges(i);
        if (fit_scale)
          rhs.row(i) << b.transpose(), soft.row(i);
        else
          rhs.row(i) = scale_ * b.transpose() + soft.row(i);
      }
      if (fit_scale) {
        const Eigen::MatrixXd Y = system_.solve(rhs);
        scale_ = joint_scale(Y.leftCols(3), Y.rightCols(3));
        X = scale_ * Y.leftCols(3) + Y.rightCols(3);
      } else {
        X = system_.solve(rhs);
      }
    }
    return X;
  }

 private:
  double w_, wb_, stay_;
  int iterations_;
  bool global_scale_;
  double scale_ = 1.0;  // with scale=global: the rest shape's scale, kept from solve to solve
  double rest_edges_ = 0;  // Σ_i Σ_j w_ij |p_i − p_j|², both directions of every edge
  Points rest_;
  std::vector<int> start_, nbr_;
  std::vector<double> wgt_;
  ShiftedCholesky system_;  // the cotangent Laplacian + the soft terms' diagonal
  std::vector<Matrix3d> rot_;

  // g_ij = ½(R_i + R_j)(p_i − p_j), j = nbr_[k]: the rest edge, turned as its two ends turn.
  Vector3d turned_edge(int i, int k) const {
    const int j = nbr_[k];
    return 0.5 * (rot_[i] + rot_[j]) * (rest_.row(i) - rest_.row(j)).transpose();
  }
  // Σ_j w_ij g_ij: vertex i's row of b(R).
  Vector3d rotated_edges(int i) const {
    Vector3d b = Vector3d::Zero();
    for (int k = start_[i]; k < start_[i + 1]; ++k) b += wgt_[k] * turned_edge(i, k);
    return b;
  }

  // The header's energy with s, ½ Σ_i Σ_j w_ij |x_i − x_j − s R_i (p_i − p_j)|² + soft terms
  // (the one the local step minimises), at x = s·Xb + Xc (Xb = A⁻¹b, Xc = A⁻¹c), is least where
  // s·G = Σ w (x_i − x_j)·R_i(p_i − p_j), G = Σ w|p_i − p_j|² (rotations keep lengths; the
  // soft terms do not depend on s). Over both directions of an edge the right side is
  // Σ w (x_i − x_j)·g_ij, so s = C / (G − B), B and C the sums of w (·_i − ·_j)·g_ij over Xb and
  // Xc. G − B is the energy's curvature in s, positive wherever the soft terms reach every
  // component (stay > 0): a relative threshold keeps the last s where it is not. Clamped to
  // [0.5, 2]: a face does not halve or double.
  double joint_scale(const Eigen::MatrixXd& Xb, const Eigen::MatrixXd& Xc) const {
    double B = 0, C = 0;
    for (int i = 0; i < static_cast<int>(rot_.size()); ++i)
      for (int k = start_[i]; k < start_[i + 1]; ++k) {
        const int j = nbr_[k];
        const Vector3d g = turned_edge(i, k);
        B += wgt_[k] * (Xb.row(i) - Xb.row(j)).dot(g.transpose());
        C += wgt_[k] * (Xc.row(i) - Xc.row(j)).dot(g.transpose());
      }
    const double den = rest_edges_ - B;
    return den > 1e-12 * rest_edges_ ? std::clamp(C / den, 0.5, 2.0) : scale_;
  }
};

}  // namespace

StrategyInfo<Deformation> arap_info() {
  return {"arap",
          "as-rigid-as-possible (Sorkine & Alexa 2007): cotangent weights, one rotation per one-ring, "
          "soft constraints; factored once per solve, local/global iterations warm-started from R",
          {{"weight", ParamType::Double, "1",
            "w: weight of each pair constraint against the cotangent ARAP energy (dimensionless)"},
           {"base_weight", ParamType::Double, "1", "weight of each base-point constraint (dimensionless)"},
           {"stay", ParamType::Double, "0.01",
            "weight pulling every vertex toward where it is now (dimensionless); keeps parts no "
            "constraint reaches, such as separate components, in place and the system regular"},
           {"iterations", ParamType::Int, "4",
            "local/global iterations per solve; each costs one 3-column back-substitution (6 with scale=global)"},
           {"scale", ParamType::Choice, "fixed",
            "fixed: F's size is kept; global: the rest shape takes one scale, solved with the positions in "
            "every global step but the base points' warm start (as similar as possible: a smaller or larger "
            "face costs nothing)",
            {"fixed", "global"}}},
          [](const Params& p) { return std::make_unique<Arap>(p); }};
}

}  // namespace mimic
