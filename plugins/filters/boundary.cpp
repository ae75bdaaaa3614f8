// `boundary`: after Amberg, Romdhani and Vetter, "Optimal Step Nonrigid ICP Algorithms for
// Surface Registration" (CVPR 2007): drop a pair whose vertex lies on the mesh's boundary, or
// whose target point lies on a border of the data. Where one surface ends and the other goes on
// (the neck below the face mesh's cut, the side of the head past a depth jump, a hole), the
// nearest point on the one that ends sits on its border and pulls the other sideways, stretching
// it along the data's edge. Pairs away from any border are the ones that say where the surface is.
//
// The target side uses Target::on_border (set for depth images: a pixel next to a hole, a depth
// jump or the image edge). Where it is empty, or does not have one flag per point, it is unknown
// and nothing is dropped for it.
#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class Boundary final : public PairFilter {
 public:
  explicit Boundary(const Params& p) : mesh_(p.get_bool("mesh")), target_(p.get_bool("target")) {}

  void reject(const Mesh& R, const Target& T, const IterationContext&, const std::vector<Pair>& pairs,
              std::vector<char>& keep) override {
    const bool use_target = target_ && static_cast<int>(T.on_border.size()) == T.size();
    if (!mesh_ && !use_target) return;
    // R's boundary is F's (the topology never changes), but a vertex's status is one half-edge
    // look-up, cheaper than caching it per mesh.
    const long n = static_cast<long>(pairs.size());
#pragma omp parallel for schedule(static) if (n > 2048)
    for (long i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      if ((mesh_ && R.is_boundary(pairs[i].vertex)) || (use_target && T.on_border[pairs[i].target]))
        keep[i] = 0;
    }
  }

 private:
  bool mesh_, target_;
};

}  // namespace

StrategyInfo<PairFilter> boundary_info() {
  return {"boundary",
          "drops pairs at the mesh's boundary or at a border of the data (Amberg et al. 2007)",
          {{"mesh", ParamType::Bool, "true", "drop pairs whose vertex is on the mesh's boundary"},
           {"target", ParamType::Bool, "true",
            "drop pairs whose target point is on a border of the data (next to a hole, a depth "
            "jump or the image edge); no effect where the target has no border flags"}},
          [](const Params& p) { return std::make_unique<Boundary>(p); }};
}

}  // namespace mimic
