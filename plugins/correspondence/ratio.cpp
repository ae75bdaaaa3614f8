// `ratio`: the seed's correspondence search. For a target point q, take the three nearest
// non-collinear base points r1..r3 on T (distances d1..d3) and their partners r'1..r'3 on R;
// among the vertices within D of q, pick the one with least
//   E' = |d1/d2 - d'1/d'2| + |d2/d3 - d'2/d'3| + |d3/d1 - d'3/d'1|.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class Ratio final : public Correspondence {
 public:
  explicit Ratio(const Params& p)
      : max_error_(p.get_double("max_error")),
        min_sine_(std::sin(p.get_double("min_angle") * M_PI / 180.0)) {
    // A bound below zero would reject every candidate, silently: the run would fit nothing.
    if (!(max_error_ >= 0)) throw InputError("ratio: max_error must be 0 or more (got " + std::to_string(max_error_) + ")");
    const double angle = p.get_double("min_angle");
    if (!(angle >= 0 && angle < 90)) throw InputError("ratio: min_angle must be in [0, 90) degrees (got " + std::to_string(angle) + ")");
  }

  std::vector<Pair> find(const Mesh& R, const Target& T, const IterationContext& ctx) override {
    const BasePoints& B = *ctx.base;
    const std::vector<int> ids = B.usable_ids();
    std::vector<Vec3> rt, rr;  // r_l on T, r'_l on R
    for (int l : ids) {
      rt.push_back(B.target.row(l).transpose());
      rr.push_back(B.ref_position(R, l));
    }
    const double bound = max_error_ * ctx.relax;  // the relaxed pass loosens the bound on E'
    const double eps = 1e-12 * ctx.radius;
    // Each point's triple depends on T and its base points alone, which stay the same from
    // iteration to iteration: sorting the base points for every point, every iteration, was a
    // third of the search. Compared exactly, so a changed T is never mistaken for the old one.
    if (!(T.points.rows() == tri_points_.rows() && T.points == tri_points_ && rt == tri_rt_)) {
      tri_.assign(T.size(), {-1, -1, -1});
#pragma omp parallel
      {
        std::vector<int> order(ids.size());
#pragma omp for schedule(static)
        for (int j = 0; j < T.size(); ++j) tri_[j] = nearest_triangle(T.points.row(j).transpose(), rt, order);
      }
      tri_points_ = T.points;
      tri_rt_ = rt;
    }
    std::vector<Pair> found(T.size());
#pragma omp parallel
    {
      std::vector<int> cand;
      std::vector<double> dist;
#pragma omp for schedule(dynamic, 256)
      for (int j = 0; j < T.size(); ++j) {
        const Vec3 q = T.points.row(j).transpose();
        const auto& tri = tri_[j];
        if (tri[2] < 0) continue;
        std::array<double, 3> d;
        for (int c = 0; c < 3; ++c) d[c] = (q - rt[tri[c]]).norm() + eps;
        ctx.mesh_index->radius(q, ctx.radius, cand, dist);
        double best = std::numeric_limits<double>::infinity();
        int best_v = -1;
        for (int v : cand) {
          const Vec3 p = R.position(v);
          std::array<double, 3> e;
          for (int c = 0; c < 3; ++c) e[c] = (p - rr[tri[c]]).norm() + eps;
          const double E = std::abs(d[0] / d[1] - e[0] / e[1]) + std::abs(d[1] / d[2] - e[1] / e[2]) +
                           std::abs(d[2] / d[0] - e[2] / e[0]);
          if (E < best) best = E, best_v = v;
        }
        if (best_v >= 0 && best <= bound) found[j] = Pair{j, best_v, best};
      }
    }
    std::vector<Pair> pairs;
    for (const Pair& p : found)
      if (p.vertex >= 0) pairs.push_back(p);
    return pairs;
  }

 private:
  // Indices (into rt) of the two base points nearest q and the nearest one after them that is
  // not collinear with both; {-1,-1,-1} if every base point is on one line.
  std::array<int, 3> nearest_triangle(const Vec3& q, const std::vector<Vec3>& rt,
                                      std::vector<int>& order) const {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return (q - rt[a]).squaredNorm() < (q - rt[b]).squaredNorm();
    });
    const Vec3 a = rt[order[0]], b = rt[order[1]];
    for (size_t c = 2; c < order.size(); ++c) {
      const Vec3 u = b - a, w = rt[order[c]] - a;
      if (u.cross(w).norm() > min_sine_ * u.norm() * w.norm()) return {order[0], order[1], order[c]};
    }
    return {-1, -1, -1};
  }

  double max_error_, min_sine_;
  // The base-point triple of every target point, for the T and base points they were found for.
  std::vector<std::array<int, 3>> tri_;
  Points tri_points_;
  std::vector<Vec3> tri_rt_;
};

}  // namespace

StrategyInfo<Correspondence> ratio_info() {
  return {"ratio",
          "the seed's search: least base-point distance-ratio error E' among vertices within D",
          {{"max_error", ParamType::Double, "inf",
            "largest E' accepted (dimensionless); multiplied by the relaxation factor at k = K"},
           {"min_angle", ParamType::Double, "10",
            "degrees: a base-point triple with a smaller angle counts as collinear"}},
          [](const Params& p) { return std::make_unique<Ratio>(p); }};
}

}  // namespace mimic
