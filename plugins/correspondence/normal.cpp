// `normal`: normal shooting (Chen & Medioni's point-to-plane search). Each vertex p of R looks
// along its own normal n, both ways, for the target surface, instead of for the nearest point:
// on a smooth fit the nearest point slides sideways, the point along the normal does not.
//
// The rule, exactly. With t = (q - p)·n (signed distance along the normal) and
// l = |(q - p) - t n| (distance from q to the line p + s n), the candidates of p are the target
// points with |t| <= max_distance and l <= lateral: a cylinder around the normal line. A cloud
// meets a line only approximately, so l may not be 0; `lateral` is that tolerance. Of the
// candidates, take the first sheet the line meets, the ones with |t| <= t0 + 2·lateral where t0
// is the least |t| (so a lip behind a lip, or the far side of a thin part, is not taken), and
// on it the point nearest the line: least l, then least |t|, then lowest index. Points within
// `lateral` of the line on a surface tilted by up to about 60° from the line lie inside that
// 2·lateral window. Pair::error = |t|, world units. A vertex with no candidate has no pair.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class NormalShooting final : public Correspondence {
 public:
  explicit NormalShooting(const Params& p)
      : max_distance_(p.get_double("max_distance")), lateral_(p.get_double("lateral")) {
    if (!(max_distance_ >= 0)) throw InputError("normal: max_distance must be >= 0");
    if (!(lateral_ >= 0)) throw InputError("normal: lateral must be >= 0");
  }

  std::vector<Pair> find(const Mesh& R, const Target& T, const IterationContext& ctx) override {
    // ctx.radius is already relaxed; an explicit bound is relaxed here, as ratio's bound on E' is.
    const double reach = max_distance_ > 0 ? max_distance_ * ctx.relax : ctx.radius;
    const double lateral = (lateral_ > 0 ? lateral_ : T.spacing()) * ctx.relax;
    if (!(reach > 0) || !(lateral > 0) || T.size() == 0) return {};
    // Every point of the cylinder lies within this of p.
    const double ball = std::sqrt(reach * reach + lateral * lateral);
    const int n = R.n_vertices();
    std::vector<Pair> found(n);
#pragma omp parallel if (n > 2048)
    {
      std::vector<int> ids;
      std::vector<double> dists;
      struct Candidate {
        int j;
        double t, l;  // |t| along the normal, distance l from the line
      };
      std::vector<Candidate> cyl;
#pragma omp for schedule(dynamic, 256)
      for (int v = 0; v < n; ++v) {
        const Vec3 p = R.position(v), nrm = R.normal(v);
        if (!(nrm.squaredNorm() > 0.5)) continue;  // no normal (isolated vertex): nowhere to shoot
        T.index().radius(p, ball, ids, dists);
        cyl.clear();
        double t0 = std::numeric_limits<double>::infinity();  // the first sheet: least |t|
        for (int j : ids) {
          const Vec3 d = T.points.row(j).transpose() - p;
          const double t = d.dot(nrm), l = (d - t * nrm).norm();
          if (std::abs(t) <= reach && l <= lateral) {
            cyl.push_back({j, std::abs(t), l});
            t0 = std::min(t0, std::abs(t));
          }
        }
        const Candidate* best = nullptr;
        for (const Candidate& c : cyl) {
          if (c.t > t0 + 2 * lateral) continue;
          if (!best || c.l < best->l || (c.l == best->l && (c.t < best->t || (c.t == best->t && c.j < best->j))))
            best = &c;
        }
        if (best) found[v] = Pair{best->j, v, best->t};
      }
    }
    std::vector<Pair> pairs;
    for (const Pair& p : found)
      if (p.target >= 0) pairs.push_back(p);
    return pairs;
  }

 private:
  double max_distance_, lateral_;
};

}  // namespace

StrategyInfo<Correspondence> normal_info() {
  return {"normal",
          "normal shooting: each vertex takes the target point nearest its normal line, on the "
          "first surface met; error = distance along the normal",
          {{"max_distance", ParamType::Double, "0",
            "world units: farthest a target point may lie along the normal, either way; 0 means D. "
            "Multiplied by the relaxation factor at k = K"},
           {"lateral", ParamType::Double, "0",
            "world units: farthest a target point may lie from the normal line; 0 means the "
            "target's point spacing (median nearest-neighbour distance). Multiplied by the "
            "relaxation factor at k = K"}},
          [](const Params& p) { return std::make_unique<NormalShooting>(p); }};
}

}  // namespace mimic
