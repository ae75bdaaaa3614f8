// `graph`: embedded deformation (Sumner, Schmid & Pauly 2007) with an optional robust data term
// (Welsch weights, as in Yao et al. 2020, "Quasi-Newton solver for robust non-rigid registration").
//
// A few hundred nodes, sampled on F's vertices, each carry an affine map A_j and a translation
// t_j. A vertex v moves with its k = 4 geodesically nearest nodes:
//   v' = Σ_j w_vj [A_j (v − g_j) + g_j + t_j],   w_vj = (1 − d_vj / d_max)², normalised,
// d_vj the geodesic distance from v to node j and d_max the distance to the (k+1)-th nearest.
// Minimises over all (A_j, t_j)
//   Σ_pairs ψ_c w² c |v'_c − u_c|² + Σ_base w_b² c |v'_c − u_c|² + stay² Σ_v |v' − v|²
//     + (n/m) [ rigid Σ_j Rot(A_j) + smooth Σ_j Σ_{k~j} |A_j (g_k − g_j) + g_j + t_j − (g_k + t_k)|² ]
// with Rot(A) = Σ_{a<b} (c_a·c_b)² + Σ_a (c_a·c_a − 1)² over A's columns c_a (Sumner's E_rot),
// c = Constraint::weight, n the vertices, m the nodes and ψ_c = 1, or with robust=true the Welsch
// weight exp(−r_c² / 2ν²) of the pair's residual r_c at the current iterate (reweighted each
// Gauss–Newton iteration). Lengths are measured in node radii, so every weight is dimensionless
// and a default means the same in metres or millimetres; the factor n/m makes `rigid` and
// `smooth` a stiffness per vertex, so their balance with the data term does not depend on how
// densely the nodes are sampled.
//
// Nodes live on R, not on F: every solve deforms R's current shape, starting from the identity
// (A_j = I, t_j = 0), with node positions g_j read off R and the geodesic weights from F (they
// depend on connectivity and rest lengths only). The alternative, transforms of F accumulated
// across solves, cannot express what the scheduler's guard makes of a step (some vertices held
// back part of the way), so R would drift from the shape the transforms describe. This way a
// solve is a function of R and the constraints alone, repeatable, and with no constraints the
// result is R itself. The regularisers then resist the change of this step, not the change from
// F; since an embedded deformation is a smooth warp, a chain of them still carries F's detail.
//
// Gauss–Newton on the 12m unknowns: the normal equations are sparse (a node couples only to the
// nodes that share a vertex with it, which are also its graph neighbours), so the pattern is
// built and analysed once in precompute. The first iteration of a solve refactors the values;
// the later ones differ only by the rotation term's linearisation (and the robust weights) and
// are solved by conjugate gradients preconditioned with that factor (10-15 iterations, each one
// back-substitution). On the 9.4k-vertex face (276 nodes, 3312 unknowns) the one factorisation,
// ~40 ms, is most of a solve.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>

#include "mimic/strategy/registry.hpp"
#include "shifted_cholesky.hpp"

namespace mimic {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using Eigen::Vector4d;

constexpr int kNearest = 4;  // nodes per vertex: Sumner et al.'s k
constexpr int kVars = 12;    // unknowns per node
constexpr int kDiag = 78;    // lower triangle of a node's 12 x 12 block
constexpr int kEdge = 48;    // a neighbour block: 3 coordinates x 4 x 4
// Within a node's unknowns, A(d, e) for e < 3 and t_d for e = 3 sit at 4d + e: grouped by output
// coordinate d, because the data and smoothness terms act on each coordinate alike, with the
// same coefficients (only Rot couples the coordinates).
inline int var(int d, int e) { return 4 * d + e; }
inline int tri(int p, int q) { return p * (p + 1) / 2 + q; }  // p >= q

// Edges of F with their rest lengths, as CSR.
struct EdgeGraph {
  std::vector<int> start, nbr;
  std::vector<double> len;
};

// Dijkstra along edges from `src`: lowers d[] where a shorter path is found, expands only below
// `bound`, and lists every vertex it lowered in `touched`. With d[] holding the distance to the
// nearest node so far, this is the farthest-point-sampling update (it stops where an older node
// is nearer); with d[] at infinity it is a plain bounded search.
void dijkstra(const EdgeGraph& g, int src, double bound, std::vector<double>& d, std::vector<int>& touched) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d[src] = 0;
  touched.push_back(src);
  q.push({0.0, src});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (int k = g.start[v]; k < g.start[v + 1]; ++k) {
      const int u = g.nbr[k];
      const double du = dv + g.len[k];
      if (du < d[u] && du < bound) {
        d[u] = du;
        touched.push_back(u);
        q.push({du, u});
      }
    }
  }
}

class GraphDeformation final : public Deformation {
 public:
  explicit GraphDeformation(const Params& p)
      : w_(p.get_double("weight")),
        wb_(p.get_double("base_weight")),
        stay_(p.get_double("stay")),
        radius_(p.get_double("node_radius")),
        rigid_(p.get_double("rigid")),
        smooth_(p.get_double("smooth")),
        iterations_(p.get_int("iterations")),
        robust_(p.get_bool("robust")),
        nu_(p.get_double("nu")) {
    if (w_ < 0 || wb_ < 0 || stay_ < 0 || rigid_ < 0 || smooth_ < 0)
      throw InputError("graph: weights must not be negative");
    if (radius_ < 0 || nu_ < 0) throw InputError("graph: node_radius and nu must not be negative");
    if (iterations_ < 1) throw InputError("graph: iterations must be at least 1");
  }

  void precompute(const Mesh& F) override {
    const auto& m = F.openmesh();
    const int n = F.n_vertices();
    r_ = radius_ > 0 ? radius_ : kDefaultRadiusEdges * F.mean_edge_length();
    if (!(r_ > 0)) throw InputError("graph: the node radius must be positive (F has no edges?)");

    EdgeGraph g;
    g.start.assign(n + 1, 0);
    for (auto vh : m.vertices()) {
      for (auto nb : m.vv_range(vh)) {
        g.nbr.push_back(nb.idx());
        g.len.push_back((m.point(vh) - m.point(nb)).norm());
      }
      g.start[vh.idx() + 1] = static_cast<int>(g.nbr.size());
    }

    // Nodes: geodesic farthest-point sampling until every vertex is within r_ of a node.
    // Deterministic (ties go to the lowest index); each connected component gets its own nodes,
    // and geodesic rather than Euclidean distance keeps the lips' nodes apart.
    // The farthest vertex comes from a max-heap with stale entries skipped (distances only
    // shrink), so sampling stays O(n log n) on large meshes.
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> nearest(n, inf);
    std::vector<int> touched;
    using Far = std::pair<double, int>;
    auto farther = [](const Far& a, const Far& b) { return a.first < b.first || (a.first == b.first && a.second > b.second); };
    std::priority_queue<Far, std::vector<Far>, decltype(farther)> heap(farther);
    for (int v = 0; v < n; ++v) heap.push({inf, v});
    node_vertex_.clear();
    while (!heap.empty()) {
      const auto [dist, far] = heap.top();
      heap.pop();
      if (dist != nearest[far]) continue;  // stale
      if (dist < r_) break;
      node_vertex_.push_back(far);
      touched.clear();
      dijkstra(g, far, inf, nearest, touched);
      for (int v : touched) heap.push({nearest[v], v});
    }
    const int nn = static_cast<int>(node_vertex_.size());

    // The k nearest nodes of each vertex, from one bounded search per node. Beyond 3 r_ a node's
    // weight would be negligible; FPS puts the nearest node within r_ of every vertex.
    const double bound = 3.0 * r_;
    std::vector<std::vector<std::pair<double, int>>> found(n);
    std::vector<double> d(n, inf);
    for (int j = 0; j < nn; ++j) {
      touched.clear();
      dijkstra(g, node_vertex_[j], bound, d, touched);
      for (int v : touched)
        if (d[v] < inf) found[v].push_back({d[v], j}), d[v] = inf;
    }
    vnode_.assign(static_cast<size_t>(n) * kNearest, 0);
    vweight_.assign(static_cast<size_t>(n) * kNearest, 0.0);
    vcount_.assign(n, 0);
    std::vector<std::pair<int, int>> edges;  // (higher node, lower node)
    for (int v = 0; v < n; ++v) {
      auto& f = found[v];
      std::sort(f.begin(), f.end());
      const int cnt = std::min<int>(kNearest, static_cast<int>(f.size()));
      const double dmax = static_cast<int>(f.size()) > kNearest ? f[kNearest].first : bound;
      double sum = 0;
      for (int a = 0; a < cnt; ++a) {
        const double x = dmax > 0 ? std::max(0.0, 1.0 - f[a].first / dmax) : 1.0;
        vnode_[v * kNearest + a] = f[a].second;
        vweight_[v * kNearest + a] = x * x;
        sum += x * x;
      }
      for (int a = 0; a < cnt; ++a)  // all at d_max (a tie): share equally
        vweight_[v * kNearest + a] = sum > 0 ? vweight_[v * kNearest + a] / sum : 1.0 / cnt;
      vcount_[v] = cnt;
      for (int a = 0; a < cnt; ++a)
        for (int b = 0; b < a; ++b) {
          const int ja = f[a].second, jb = f[b].second;
          edges.push_back({std::max(ja, jb), std::min(ja, jb)});
        }
    }
    // Sumner's graph: two nodes are neighbours when they influence a common vertex.
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    edges_ = edges;
    auto edge_index = [&](int a, int b) {
      const std::pair<int, int> key{std::max(a, b), std::min(a, b)};
      return static_cast<int>(std::lower_bound(edges_.begin(), edges_.end(), key) - edges_.begin());
    };
    vedge_.assign(static_cast<size_t>(n) * kNearest * kNearest, -1);
    for (int v = 0; v < n; ++v)
      for (int a = 0; a < vcount_[v]; ++a)
        for (int b = 0; b < vcount_[v]; ++b)
          if (a != b) vedge_[(v * kNearest + a) * kNearest + b] = edge_index(vnode_[v * kNearest + a], vnode_[v * kNearest + b]);

    // The normal equations' pattern (lower triangle): full 12 x 12 blocks on the diagonal, and
    // per graph edge the coordinate-diagonal 4 x 4 blocks. Fixed for the run: analysed once.
    const int N = kVars * nn;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(nn) * kDiag + edges_.size() * kEdge);
    for (int j = 0; j < nn; ++j)
      for (int p = 0; p < kVars; ++p)
        for (int q = 0; q <= p; ++q) t.emplace_back(kVars * j + p, kVars * j + q, 0.0);
    for (const auto& [hi, lo] : edges_)
      for (int c = 0; c < 3; ++c)
        for (int e = 0; e < 4; ++e)
          for (int f = 0; f < 4; ++f) t.emplace_back(kVars * hi + var(c, e), kVars * lo + var(c, f), 0.0);
    H_.resize(N, N);
    H_.setFromTriplets(t.begin(), t.end());
    H_.makeCompressed();
    auto slot = [&](int row, int col) {
      const int* b = H_.innerIndexPtr() + H_.outerIndexPtr()[col];
      const int* e = H_.innerIndexPtr() + H_.outerIndexPtr()[col + 1];
      return static_cast<int>(std::lower_bound(b, e, row) - H_.innerIndexPtr());
    };
    diag_slot_.resize(static_cast<size_t>(nn) * kDiag);
    for (int j = 0; j < nn; ++j)
      for (int p = 0; p < kVars; ++p)
        for (int q = 0; q <= p; ++q) diag_slot_[j * kDiag + tri(p, q)] = slot(kVars * j + p, kVars * j + q);
    edge_slot_.resize(edges_.size() * kEdge);
    for (size_t k = 0; k < edges_.size(); ++k)
      for (int c = 0; c < 3; ++c)
        for (int e = 0; e < 4; ++e)
          for (int f = 0; f < 4; ++f)
            edge_slot_[k * kEdge + c * 16 + e * 4 + f] =
                slot(kVars * edges_[k].first + var(c, e), kVars * edges_[k].second + var(c, f));
    // The 12 x 12 blocks make the factor dense-ish; nested dissection (NESDIS) fills it about
    // 30% less than CHOLMOD's default AMD here, so let the analysis try every ordering once.
    solver_.cholmod().nmethods = 9;
    const SerialOpenMP serial;
    solver_.analyzePattern(H_);
  }

  Points solve(const Mesh& R, const std::vector<Constraint>& pairs, const std::vector<Constraint>& base,
               const IterationContext&) override {
    const Points P = R.positions();
    if (pairs.empty() && base.empty()) return P;
    const int n = R.n_vertices();
    if (n != static_cast<int>(vcount_.size())) throw std::logic_error("graph: solve on a mesh other than the precomputed one");
    const int nn = static_cast<int>(node_vertex_.size());

    // Work in node radii around R's centroid: conditioning, and unit-free weights.
    const double s = 1.0 / r_;
    const Vector3d o = P.colwise().mean().transpose();
    Eigen::MatrixX3d X(n, 3);
    for (int v = 0; v < n; ++v) X.row(v) = s * (P.row(v).transpose() - o).transpose();
    g_.resize(nn, 3);
    for (int j = 0; j < nn; ++j) g_.row(j) = X.row(node_vertex_[j]);
    // v' = base_v + Σ_a coef_va · (A_j(d,0), A_j(d,1), A_j(d,2), t_jd) per coordinate d.
    coef_.resize(static_cast<size_t>(n) * kNearest);
    base_.resize(n, 3);
    for (int v = 0; v < n; ++v) {
      Vector3d b = Vector3d::Zero();
      for (int a = 0; a < vcount_[v]; ++a) {
        const int j = vnode_[v * kNearest + a];
        const double w = vweight_[v * kNearest + a];
        const Vector3d off = (X.row(v) - g_.row(j)).transpose();
        coef_[v * kNearest + a] << w * off, w;
        b += w * g_.row(j).transpose();
      }
      base_.row(v) = b.transpose();
    }

    struct Soft {
      int v;
      Vector3d u;
      double w;  // w² c, before any robust weight
    };
    std::vector<Soft> pc, bc;
    for (const Constraint& c : pairs) pc.push_back({c.vertex, s * (c.position - o), w_ * w_ * c.weight});
    for (const Constraint& c : base) bc.push_back({c.vertex, s * (c.position - o), wb_ * wb_ * c.weight});

    // Welsch scale: given, or 3 x the median residual of the pairs at the start of this solve
    // (Yao et al. start from the median); floored so that already-met constraints do not make
    // every other pair an outlier.
    double nu = nu_ * s;
    if (robust_ && nu_ == 0 && !pc.empty()) {
      std::vector<double> r0;
      for (const Soft& c : pc) r0.push_back((X.row(c.v).transpose() - c.u).norm());
      std::nth_element(r0.begin(), r0.begin() + r0.size() / 2, r0.end());
      nu = std::max(3.0 * r0[r0.size() / 2], kMinNu);
    }
    if (robust_) nu = std::max(nu, kMinNu);

    const double wrot = rigid_ * n / std::max(nn, 1), wreg = smooth_ * n / std::max(nn, 1);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kVars * nn);
    for (int j = 0; j < nn; ++j)
      for (int c = 0; c < 3; ++c) x[kVars * j + var(c, c)] = 1.0;

    Eigen::VectorXd omega(n);  // per vertex: total soft weight and weighted target
    Eigen::MatrixX3d goal(n, 3);
    std::vector<double> psi(pc.size(), 1.0);
    Eigen::MatrixX3d Y;
    for (int it = 0; it < iterations_; ++it) {
      deform(x, Y);
      if (robust_)
        for (size_t i = 0; i < pc.size(); ++i)
          psi[i] = std::exp(-(Y.row(pc[i].v).transpose() - pc[i].u).squaredNorm() / (2 * nu * nu));
      omega.setConstant(stay_ * stay_);
      goal = stay_ * stay_ * X;
      for (const Soft& c : bc) omega[c.v] += c.w, goal.row(c.v) += c.w * c.u.transpose();
      for (size_t i = 0; i < pc.size(); ++i)
        omega[pc[i].v] += psi[i] * pc[i].w, goal.row(pc[i].v) += psi[i] * pc[i].w * pc[i].u.transpose();
      for (int v = 0; v < n; ++v)
        if (omega[v] > 0) goal.row(v) /= omega[v];

      Eigen::VectorXd grad;
      assemble(x, Y, omega, goal, wrot, wreg, grad);
      // The first iteration factors the normal equations; later ones change them only by the
      // rotation term's linearisation (and the robust weights), so they are solved by conjugate
      // gradients preconditioned with that factor, a few back-substitutions instead of a
      // factorisation each (PERF_NOTES.md: an old factor preconditions in about 3 iterations).
      Eigen::VectorXd step;
      if (it == 0 || !pcg(grad, step)) {
        {
          const SerialOpenMP serial;
          solver_.factorize(H_);
        }
        if (solver_.info() != Eigen::Success) throw std::runtime_error("graph: the normal equations are singular");
        step = [&] {
          const SerialOpenMP serial;
          return Eigen::VectorXd(solver_.solve(-grad));
        }();
      }
      // Gauss–Newton with backtracking: Rot is quartic, so a full step may overshoot.
      const double e0 = energy(x, Y, omega, goal, wrot, wreg);
      double t = 1.0, e1 = e0;
      bool moved = false;
      Eigen::MatrixX3d Yt;
      for (int tries = 0; tries < 6; ++tries, t *= 0.5) {
        const Eigen::VectorXd xt = x + t * step;
        deform(xt, Yt);
        e1 = energy(xt, Yt, omega, goal, wrot, wreg);
        if (e1 <= e0) {
          x = xt;
          moved = true;
          break;
        }
      }
      // Rot leaves residuals at the optimum, so Gauss–Newton converges only linearly near it: stop
      // once a step no longer pays, rather than after every iteration allowed.
      if (!moved || e0 - e1 <= kEnergyTol * e0 || t * step.cwiseAbs().maxCoeff() < kStepTol) break;
    }
    deform(x, Y);
    Points out(n, 3);
    for (int v = 0; v < n; ++v) out.row(v) = (o + r_ * Y.row(v).transpose()).transpose();
    return out;
  }

 private:
  static constexpr double kDefaultRadiusEdges = 5.0;  // node_radius = 0: this many mean edges of F
  static constexpr double kMinNu = 1e-3;              // node radii
  static constexpr double kDamping = 1e-9;            // Levenberg term: keeps lone nodes regular
  // Converged when no unknown moves by more than this, in node radii (A is dimensionless): on a
  // face with 16 mm nodes, 16 µm, far below what depth data resolve.
  static constexpr double kStepTol = 1e-3;
  static constexpr double kEnergyTol = 1e-5;  // relative decrease of the energy by one step
  static constexpr int kMaxCg = 25;                   // beyond this, refactor instead

  // Solves H_ step = −grad by conjugate gradients preconditioned with the current factor of an
  // older H_. False (and `step` unusable) if it does not converge within kMaxCg iterations.
  bool pcg(const Eigen::VectorXd& grad, Eigen::VectorXd& step) const {
    const auto H = H_.selfadjointView<Eigen::Lower>();
    const SerialOpenMP serial;  // for CHOLMOD's solves
    Eigen::VectorXd r = -grad;
    const double stop = 1e-8 * r.squaredNorm();  // a relative residual of 1e-4: GN steps need no more
    step = Eigen::VectorXd::Zero(r.size());
    Eigen::VectorXd z = solver_.solve(r), p = z, Hp;
    double rz = r.dot(z);
    for (int k = 0; k < kMaxCg; ++k) {
      if (r.squaredNorm() <= stop) return true;
      Hp = H * p;
      const double a = rz / p.dot(Hp);
      step += a * p;
      r -= a * Hp;
      z = solver_.solve(r);
      const double rz1 = r.dot(z);
      p = z + (rz1 / rz) * p;
      rz = rz1;
    }
    return r.squaredNorm() <= stop;
  }

  // Vertex positions (node radii) for unknowns x.
  void deform(const Eigen::VectorXd& x, Eigen::MatrixX3d& Y) const {
    const int n = static_cast<int>(vcount_.size());
    Y = base_;
    for (int v = 0; v < n; ++v)
      for (int a = 0; a < vcount_[v]; ++a) {
        const Vector4d& c = coef_[v * kNearest + a];
        const double* xj = x.data() + kVars * vnode_[v * kNearest + a];
        for (int d = 0; d < 3; ++d) Y(v, d) += c.dot(Eigen::Map<const Vector4d>(xj + 4 * d));
      }
  }

  // j's smoothness residual toward its neighbour k.
  Vector3d reg_residual(const Eigen::VectorXd& x, int j, int k) const {
    const Vector3d dv = (g_.row(k) - g_.row(j)).transpose();
    Vector3d e;
    for (int d = 0; d < 3; ++d) {
      const double* xj = x.data() + kVars * j + 4 * d;
      e[d] = xj[0] * dv[0] + xj[1] * dv[1] + xj[2] * dv[2] + xj[3] - x[kVars * k + var(d, 3)] - dv[d];
    }
    return e;
  }

  double energy(const Eigen::VectorXd& x, const Eigen::MatrixX3d& Y, const Eigen::VectorXd& omega,
                const Eigen::MatrixX3d& goal, double wrot, double wreg) const {
    double e = 0;
    for (int v = 0; v < Y.rows(); ++v) e += omega[v] * (Y.row(v) - goal.row(v)).squaredNorm();
    for (const auto& [hi, lo] : edges_)
      e += wreg * (reg_residual(x, hi, lo).squaredNorm() + reg_residual(x, lo, hi).squaredNorm());
    const int nn = static_cast<int>(node_vertex_.size());
    for (int j = 0; j < nn; ++j) {
      const auto c = columns(x, j);
      for (int a = 0; a < 3; ++a) {
        e += wrot * std::pow(c[a].squaredNorm() - 1, 2);
        for (int b = a + 1; b < 3; ++b) e += wrot * std::pow(c[a].dot(c[b]), 2);
      }
    }
    return e;
  }

  std::array<Vector3d, 3> columns(const Eigen::VectorXd& x, int j) const {
    std::array<Vector3d, 3> c;
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d < 3; ++d) c[a][d] = x[kVars * j + var(d, a)];
    return c;
  }

  // Gauss–Newton normal equations at x: the values of H_ (JᵀWJ plus damping) and the gradient JᵀWr.
  void assemble(const Eigen::VectorXd& x, const Eigen::MatrixX3d& Y, const Eigen::VectorXd& omega,
                const Eigen::MatrixX3d& goal, double wrot, double wreg, Eigen::VectorXd& grad) {
    const int n = static_cast<int>(vcount_.size()), nn = static_cast<int>(node_vertex_.size());
    hd_.assign(nn, Matrix4d::Zero());
    he_.assign(edges_.size(), Matrix4d::Zero());
    grad = Eigen::VectorXd::Zero(kVars * nn);
    for (int v = 0; v < n; ++v) {
      if (!(omega[v] > 0)) continue;
      const Vector3d r = (Y.row(v) - goal.row(v)).transpose();
      for (int a = 0; a < vcount_[v]; ++a) {
        const int ja = vnode_[v * kNearest + a];
        const Vector4d& ca = coef_[v * kNearest + a];
        for (int d = 0; d < 3; ++d) grad.segment<4>(kVars * ja + 4 * d) += omega[v] * r[d] * ca;
        hd_[ja] += omega[v] * ca * ca.transpose();
        for (int b = 0; b < vcount_[v]; ++b) {
          const int jb = vnode_[v * kNearest + b];
          if (jb < ja) he_[vedge_[(v * kNearest + a) * kNearest + b]] += omega[v] * ca * coef_[v * kNearest + b].transpose();
        }
      }
    }
    const Vector4d beta(0, 0, 0, -1);
    for (size_t k = 0; k < edges_.size(); ++k) {
      const auto [hi, lo] = edges_[k];
      for (const auto& [j, l] : {std::pair<int, int>{hi, lo}, std::pair<int, int>{lo, hi}}) {
        const Vector3d dv = (g_.row(l) - g_.row(j)).transpose();
        const Vector4d alpha(dv[0], dv[1], dv[2], 1.0);
        const Vector3d e = reg_residual(x, j, l);
        for (int d = 0; d < 3; ++d) {
          grad.segment<4>(kVars * j + 4 * d) += wreg * e[d] * alpha;
          grad.segment<4>(kVars * l + 4 * d) += wreg * e[d] * beta;
        }
        hd_[j] += wreg * alpha * alpha.transpose();
        hd_[l] += wreg * beta * beta.transpose();
        he_[k] += j == hi ? Matrix4d(wreg * alpha * beta.transpose()) : Matrix4d(wreg * beta * alpha.transpose());
      }
    }
    double* val = H_.valuePtr();
    for (int j = 0; j < nn; ++j) {
      Eigen::Matrix<double, kVars, kVars> B = Eigen::Matrix<double, kVars, kVars>::Zero();
      for (int d = 0; d < 3; ++d) B.block<4, 4>(4 * d, 4 * d) = hd_[j];
      // Rot: six residuals on A's columns; J rows over the 12 unknowns.
      const auto c = columns(x, j);
      auto add_rot = [&](double res, const Eigen::Matrix<double, kVars, 1>& Jr) {
        B += wrot * Jr * Jr.transpose();
        grad.segment<kVars>(kVars * j) += wrot * res * Jr;
      };
      for (int a = 0; a < 3; ++a) {
        Eigen::Matrix<double, kVars, 1> Jr = Eigen::Matrix<double, kVars, 1>::Zero();
        for (int d = 0; d < 3; ++d) Jr[var(d, a)] = 2 * c[a][d];
        add_rot(c[a].squaredNorm() - 1, Jr);
        for (int b = a + 1; b < 3; ++b) {
          Jr.setZero();
          for (int d = 0; d < 3; ++d) Jr[var(d, a)] = c[b][d], Jr[var(d, b)] = c[a][d];
          add_rot(c[a].dot(c[b]), Jr);
        }
      }
      B.diagonal().array() += kDamping;
      for (int p = 0; p < kVars; ++p)
        for (int q = 0; q <= p; ++q) val[diag_slot_[j * kDiag + tri(p, q)]] = B(p, q);
    }
    for (size_t k = 0; k < edges_.size(); ++k)
      for (int d = 0; d < 3; ++d)
        for (int e = 0; e < 4; ++e)
          for (int f = 0; f < 4; ++f) val[edge_slot_[k * kEdge + d * 16 + e * 4 + f]] = he_[k](e, f);
  }

  double w_, wb_, stay_, radius_, rigid_, smooth_;
  int iterations_;
  bool robust_;
  double nu_;

  double r_ = 0;  // the node radius in use, world units
  std::vector<int> node_vertex_;
  std::vector<int> vnode_, vcount_, vedge_;
  std::vector<double> vweight_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<int> diag_slot_, edge_slot_;
  SpMat H_;
  Eigen::CholmodSupernodalLLT<SpMat> solver_;
  // Per solve / per iteration scratch.
  Eigen::MatrixX3d g_, base_;
  std::vector<Vector4d, Eigen::aligned_allocator<Vector4d>> coef_;
  std::vector<Matrix4d, Eigen::aligned_allocator<Matrix4d>> hd_, he_;
};

}  // namespace

StrategyInfo<Deformation> graph_info() {
  return {"graph",
          "embedded deformation (Sumner et al. 2007): affine nodes on the surface, rigidity and "
          "smoothness terms, Gauss-Newton; optional robust Welsch data weights (Yao et al. 2020)",
          {{"weight", ParamType::Double, "1", "w: weight of each pair constraint (dimensionless; lengths in node radii)"},
           {"base_weight", ParamType::Double, "1", "weight of each base-point constraint (dimensionless)"},
           {"stay", ParamType::Double, "0.01",
            "weight pulling every vertex toward where it is now (dimensionless); holds what no constraint reaches"},
           {"node_radius", ParamType::Double, "0",
            "node sampling radius, world units (geodesic farthest-point sampling); 0 = 5 mean edge lengths of F"},
           {"rigid", ParamType::Double, "1",
            "E_rot: how strongly each node's A stays a rotation (dimensionless, per vertex)"},
           {"smooth", ParamType::Double, "0.01",
            "E_reg: how strongly neighbouring nodes agree (dimensionless, per vertex; lengths in node radii)"},
           {"iterations", ParamType::Int, "5",
            "Gauss-Newton iterations per solve, at most (it stops once converged, typically after 3)"},
           {"robust", ParamType::Bool, "false",
            "Welsch weights exp(-r^2/2nu^2) on the pair constraints, re-evaluated each Gauss-Newton iteration"},
           {"nu", ParamType::Double, "0",
            "Welsch scale, world units; 0 = 3 x the median pair residual at the start of each solve"}},
          [](const Params& p) { return std::make_unique<GraphDeformation>(p); }};
}

}  // namespace mimic
