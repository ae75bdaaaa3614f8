// `normal_angle`: rejects pairs whose normals disagree, the angle between n(q) and n(p) above
// `max_angle`. It catches what the crossing test misses for close pairs (its threshold
// |q - p| / D goes to 0 there): a vertex matched to the other side of a thin part, to the inside
// of the mouth, or to a surface seen edge-on.
//
// Not relaxed on the last pass: the relaxed pass widens the search, so it meets more of those
// pairs, and how far apart two orientations are does not grow with D.
#include <cmath>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class NormalAngle final : public PairFilter {
 public:
  explicit NormalAngle(const Params& p) : max_angle_(p.get_double("max_angle")) {
    if (!(max_angle_ >= 0 && max_angle_ <= 180)) throw InputError("normal_angle: max_angle must be in [0, 180] degrees");
    min_cos_ = std::cos(max_angle_ * M_PI / 180.0);
  }

  void reject(const Mesh& R, const Target& T, const IterationContext&, const std::vector<Pair>& pairs,
              std::vector<char>& keep) override {
    if (max_angle_ >= 180) return;  // every angle passes
    const long n = static_cast<long>(pairs.size());
#pragma omp parallel for schedule(static) if (n > 2048)
    for (long i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      const Vec3 a = T.normals.row(pairs[i].target).transpose(), b = R.normal(pairs[i].vertex);
      // Normals are unit, but normalise anyway so a sloppy input normal does not shift the angle;
      // a zero normal has no direction and fails (`!(x >= y)` also catches NaN).
      const double len = a.norm() * b.norm();
      if (!(len > 0) || !(a.dot(b) >= min_cos_ * len)) keep[i] = 0;
    }
  }

 private:
  double max_angle_, min_cos_ = 0;
};

}  // namespace

StrategyInfo<PairFilter> normal_angle_info() {
  return {"normal_angle",
          "rejects pairs whose normals differ by more than max_angle",
          {{"max_angle", ParamType::Double, "60",
            "degrees, 0..180: largest angle between the target point's and the vertex's normals "
            "(not relaxed at k = K)"}},
          [](const Params& p) { return std::make_unique<NormalAngle>(p); }};
}

}  // namespace mimic
