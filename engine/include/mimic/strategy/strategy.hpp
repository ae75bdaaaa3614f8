#pragma once
// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// The three strategy families. A strategy takes a const mesh and an iteration context and
// returns plain data; it keeps its own scratch in members. See plugins/ for one file each.
#include <memory>
#include <vector>

#include "mimic/geometry/base_points.hpp"
#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic {

// What every strategy may know about the iteration it runs in.
struct IterationContext {
  int k = 1;             // this iteration, 1-based; 0 for the base points' warm start
  int K = 1;             // number of iterations
  bool relaxed = false;  // the last iteration, with the search criteria relaxed
  double relax = 1.0;    // factor on the search criteria this iteration (1 unless relaxed)
  double radius = 0.0;   // D for this iteration, world units, relaxation already applied
  double step = 1.0;     // fraction of the way a constrained vertex moves this iteration
  // F's mean edge over the edge the weights are set for (SchedulerOptions::edge_unit); 1 when
  // they are set for F's own. A deformation whose balance of terms depends on the edge length
  // scales its weights by a power of this (`laplacian`: the square), so that a denser mesh of
  // one face fits alike.
  double edge_ratio = 1.0;
  const BasePoints* base = nullptr;         // r'_l follow R; r_l are in R's frame
  const PointIndex* mesh_index = nullptr;  // kd-tree over R's current vertex positions
};

class Correspondence {
 public:
  virtual ~Correspondence() = default;
  // Candidate pairs between target points and vertices of R; lower Pair::error is better.
  virtual std::vector<Pair> find(const Mesh& R, const Target& T, const IterationContext& ctx) = 0;
};

class PairFilter {
 public:
  virtual ~PairFilter() = default;
  // Rejects pairs by clearing keep[i]; looks only at pairs with keep[i] set and never sets one.
  // pairs.size() == keep.size().
  virtual void reject(const Mesh& R, const Target& T, const IterationContext& ctx,
                      const std::vector<Pair>& pairs, std::vector<char>& keep) = 0;
};

class Deformation {
 public:
  virtual ~Deformation() = default;
  // Once per run, on the reference F: factor whatever does not change between iterations.
  virtual void precompute(const Mesh& F) = 0;
  // New positions for R (#V by 3). `pairs` come from the kept correspondences, `base` from the
  // base points; each strategy weighs the two with its own parameters. With no constraints at
  // all the result is R's current shape.
  virtual Points solve(const Mesh& R, const std::vector<Constraint>& pairs,
                       const std::vector<Constraint>& base, const IterationContext& ctx) = 0;
};

// The soft positional terms a quadratic deformation adds to its normal equations: per vertex,
// diag = stay^2 + the sum of w^2 * weight over its constraints, and rhs (#V by 3) = stay^2 * P
// + the same weights times the constraint positions. P: R's current positions, #V by 3.
struct SoftTerms {
  Eigen::VectorXd diag;
  Eigen::MatrixXd rhs;
};
inline SoftTerms soft_terms(const Points& P, const std::vector<Constraint>& pairs, double w,
                            const std::vector<Constraint>& base, double w_base, double stay) {
  SoftTerms t{Eigen::VectorXd::Constant(P.rows(), stay * stay), stay * stay * Eigen::MatrixXd(P)};
  for (const auto* cs : {&pairs, &base}) {
    const double w2 = cs == &pairs ? w * w : w_base * w_base;
    for (const Constraint& c : *cs) {
      t.diag[c.vertex] += w2 * c.weight;
      t.rhs.row(c.vertex) += w2 * c.weight * c.position.transpose();
    }
  }
  return t;
}

// Puts the change R0 -> R1 (two fits of F, to B neutral and to B with the expression) onto F.
class Transfer {
 public:
  virtual ~Transfer() = default;
  // Once, on the reference F.
  virtual void precompute(const Mesh& F) = 0;
  // F with the expression: #V by 3. R0 and R1 are #V by 3 positions of F's topology, in F's
  // frame. R0 == R1 must return F.
  virtual Points apply(const Mesh& F, const Points& R0, const Points& R1) = 0;
};

}  // namespace mimic
