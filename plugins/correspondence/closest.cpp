// `closest`: plain closest point within D, the ICP classic. `direction` says who looks for whom:
//   target: each target point q finds its nearest vertex p of R with |p - q| <= D;
//   mesh:   each vertex p of R finds its nearest target point q with |q - p| <= D;
//   both:   the union of the two, each (target, vertex) pair once.
// Pair::error is |q - p|, world units.
//
// Why `target` is the default: it is the seed's loop ("for each target point q_j, find c(q_j)"),
// so the correspondence T -> F and the unmatched target points that mimic reports keep their
// meaning. And a depth image is denser than a face mesh (several pixels per vertex): every vertex
// under the data gets several target points, and the scheduler moves it to their mean, which is
// the centroid of the patch of T nearest to it, a better estimate of the surface under the vertex
// than any single pixel. `mesh` gives one pixel per vertex (the data's quantisation, none of its
// noise averaged out) and never reaches parts of T that are no vertex's nearest point; its one
// advantage is at the mesh's border: data past it (neck below the cut, side of the head) pulls a
// border vertex only toward the nearest point, while with `target` every such point whose
// nearest vertex is the border vertex pulls it outward (a border vertex's nearest-vertex cell is
// unbounded). With `target`, put `boundary` in the filters where that matters.

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

enum class Direction { Target, Mesh, Both };

Direction parse_direction(const std::string& s) {
  if (s == "mesh") return Direction::Mesh;
  if (s == "both") return Direction::Both;
  return Direction::Target;  // Params has already checked the choice
}

class Closest final : public Correspondence {
 public:
  explicit Closest(const Params& p) : direction_(parse_direction(p.get_string("direction"))) {}

  std::vector<Pair> find(const Mesh& R, const Target& T, const IterationContext& ctx) override {
    const double D = ctx.radius;
    // Written per index, compacted in order below: deterministic for any thread count.
    std::vector<Pair> from_target, from_mesh;
    if (direction_ != Direction::Mesh) {
      const int n = T.size();
      from_target.assign(n, Pair{});
#pragma omp parallel for schedule(static) if (n > 2048)
      for (int j = 0; j < n; ++j) {
        double d = 0;
        // A nearest query with a cut-off: the best candidate only, far cheaper than a radius search.
        const int v = ctx.mesh_index->nearest(T.points.row(j).transpose(), D, &d);
        if (v >= 0) from_target[j] = Pair{j, v, d};
      }
    }
    if (direction_ != Direction::Target) {
      const int n = R.n_vertices();
      from_mesh.assign(n, Pair{});
#pragma omp parallel for schedule(static) if (n > 2048)
      for (int v = 0; v < n; ++v) {
        double d = 0;
        const int j = T.index().nearest(R.position(v), D, &d);
        if (j >= 0) from_mesh[v] = Pair{j, v, d};
      }
    }
    std::vector<Pair> pairs;
    pairs.reserve(from_target.size() + from_mesh.size());
    for (const Pair& p : from_target)
      if (p.vertex >= 0) pairs.push_back(p);
    for (const Pair& p : from_mesh) {
      if (p.vertex < 0) continue;
      // The same pair found both ways: target j's own nearest vertex is this one. Keep it once.
      if (!from_target.empty() && from_target[p.target].vertex == p.vertex) continue;
      pairs.push_back(p);
    }
    return pairs;
  }

 private:
  Direction direction_;
};

}  // namespace

StrategyInfo<Correspondence> closest_info() {
  return {"closest",
          "closest point within D (kd-tree nearest neighbour); error = distance",
          {{"direction", ParamType::Choice, "target",
            "target: each target point to its nearest vertex within D (world units); mesh: each "
            "vertex to its nearest target point within D; both: the union, no pair twice",
            {"target", "mesh", "both"}}},
          [](const Params& p) { return std::make_unique<Closest>(p); }};
}

}  // namespace mimic
