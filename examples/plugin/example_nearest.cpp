// `example_nearest`, a correspondence strategy in a plugin: each target point q is matched to
// the nearest vertex of R within D whose normal is within `max_angle` of q's normal. The error
// of a pair is its distance. docs/plugins.md walks through this file.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "mimic/strategy/plugin.hpp"  // MIMIC_PLUGIN, and through it the registry and strategy interfaces

namespace {

using namespace mimic;

class Nearest final : public Correspondence {
 public:
  explicit Nearest(const Params& p) : max_angle_(p.get_double("max_angle")), skip_border_(p.get_bool("skip_border")) {
    // A bad value is the user's mistake: InputError reaches them as one message, exit code 2.
    if (!(max_angle_ > 0 && max_angle_ <= 180))
      throw InputError("example_nearest: max_angle must be in (0, 180] degrees, not " + p.get_string("max_angle"));
  }

  std::vector<Pair> find(const Mesh& R, const Target& T, const IterationContext& ctx) override {
    // The last iteration relaxes the search criteria: D is already relaxed in ctx.radius, and
    // the angle bound widens by the same factor.
    const double cos_max = std::cos(std::min(180.0, max_angle_ * ctx.relax) * M_PI / 180.0);
    std::vector<Pair> found(T.size());
#pragma omp parallel
    {
      std::vector<int> cand;  // per-thread scratch
      std::vector<double> dist;
#pragma omp for schedule(dynamic, 256)
      for (int j = 0; j < T.size(); ++j) {
        if (skip_border_ && !T.on_border.empty() && T.on_border[j]) continue;
        const Vec3 q = T.points.row(j).transpose(), n = T.normals.row(j).transpose();
        ctx.mesh_index->radius(q, ctx.radius, cand, dist);  // closest first
        for (size_t c = 0; c < cand.size(); ++c)
          if (R.normal(cand[c]).dot(n) >= cos_max) {
            found[j] = Pair{j, cand[c], dist[c]};
            break;
          }
      }
    }
    std::vector<Pair> pairs;
    for (const Pair& p : found)
      if (p.vertex >= 0) pairs.push_back(p);
    return pairs;
  }

 private:
  double max_angle_;
  bool skip_border_;
};

void register_strategies(Registry& registry) {
  registry.correspondence.add(
      {"example_nearest",
       "(example plugin) the nearest vertex within D whose normal is within max_angle of the target point's",
       {{"max_angle", ParamType::Double, "60",
         "degrees: largest angle between the two normals; multiplied by the relaxation factor at k = K"},
        {"skip_border", ParamType::Bool, "false", "leave target points on a border of the data unmatched"}},
       [](const Params& p) { return std::make_unique<Nearest>(p); }});
}

}  // namespace

// The entry point: reports MIMIC_PLUGIN_ABI_VERSION, a name and a version, and the function
// that registers the strategies.
MIMIC_PLUGIN("example", EXAMPLE_VERSION, register_strategies)
