// `crossing`: the seed's test against surface self-intersection. Keep a pair (p, q) only if
//   cos θ(q) + cos θ(p) < |q - p| / D,
// θ(q) the angle between q's normal and p - q, θ(p) the angle between p's normal and q - p.
// Parallel surfaces facing the same way sum to 0 (kept); normals facing each other across the
// gap sum to about 2 (rejected).
#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class Crossing final : public PairFilter {
 public:
  explicit Crossing(const Params& p) : margin_(p.get_double("margin")) {}

  void reject(const Mesh& R, const Target& T, const IterationContext& ctx,
              const std::vector<Pair>& pairs, std::vector<char>& keep) override {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(pairs.size()); ++i) {
      if (!keep[i]) continue;
      const Vec3 p = R.position(pairs[i].vertex), q = T.points.row(pairs[i].target).transpose();
      const double d = (q - p).norm();
      if (d == 0.0) continue;  // coincident: no direction, nothing can cross
      const Vec3 u = (p - q) / d;
      const double cq = T.normals.row(pairs[i].target).dot(u.transpose());
      const double cp = R.normal(pairs[i].vertex).dot(-u);
      if (!(cq + cp < d / ctx.radius + margin_)) keep[i] = 0;
    }
  }

 private:
  double margin_;
};

}  // namespace

StrategyInfo<PairFilter> crossing_info() {
  return {"crossing",
          "the seed's crossing check: keep (p,q) iff cos θ(q) + cos θ(p) < |q-p|/D",
          {{"margin", ParamType::Double, "0",
            "added to the right-hand side |q-p|/D (dimensionless); 0 is the seed's rule"}},
          [](const Params& p) { return std::make_unique<Crossing>(p); }};
}

}  // namespace mimic
