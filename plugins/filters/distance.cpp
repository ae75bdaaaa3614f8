// `distance`: rejects pairs whose points lie far apart, |q - p| > bound. The bound is absolute
// (`max`), relative (`k` times the median |q - p| of the pairs still kept, so it follows the
// fit as it converges and does not depend on the mesh's units), or the smaller of the two.
// On the relaxed last pass the bound is multiplied by the relaxation factor, like D itself.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

class Distance final : public PairFilter {
 public:
  explicit Distance(const Params& p) : max_(p.get_double("max")), k_(p.get_double("k")) {
    if (!(max_ >= 0)) throw InputError("distance: max must be >= 0");
    if (!(k_ >= 0)) throw InputError("distance: k must be >= 0");
  }

  void reject(const Mesh& R, const Target& T, const IterationContext& ctx,
              const std::vector<Pair>& pairs, std::vector<char>& keep) override {
    const long n = static_cast<long>(pairs.size());
    std::vector<double> d(n, 0.0);
#pragma omp parallel for schedule(static) if (n > 2048)
    for (long i = 0; i < n; ++i)
      if (keep[i]) d[i] = (T.points.row(pairs[i].target).transpose() - R.position(pairs[i].vertex)).norm();

    double bound = std::numeric_limits<double>::infinity();
    if (max_ > 0) bound = max_;
    if (k_ > 0) {
      std::vector<double> kept;
      for (long i = 0; i < n; ++i)
        if (keep[i]) kept.push_back(d[i]);
      const double med = median(kept);
      // A median of 0 (most pairs coincide) would reject every pair not exactly on its target,
      // which says nothing about outliers: the relative bound is then left unused.
      if (med > 0) bound = std::min(bound, k_ * med);
    }
    if (!std::isfinite(bound)) return;
    bound *= ctx.relax;
    for (long i = 0; i < n; ++i)
      if (keep[i] && d[i] > bound) keep[i] = 0;
  }

 private:
  // The median; for an even count, the mean of the two middle values. 0 for none.
  static double median(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    if (v.size() % 2) return v[h];
    const double upper = v[h];
    const double lower = *std::max_element(v.begin(), v.begin() + h);
    return 0.5 * (lower + upper);
  }

  double max_, k_;
};

}  // namespace

StrategyInfo<PairFilter> distance_info() {
  return {"distance",
          "rejects pairs with |q-p| above an absolute bound and/or k times the median |q-p|",
          {{"max", ParamType::Double, "0",
            "world units: reject pairs with |q-p| > max; 0 = unused. Multiplied by the relaxation "
            "factor at k = K"},
           {"k", ParamType::Double, "3",
            "dimensionless: reject pairs with |q-p| > k times the median |q-p| of the pairs still "
            "kept; 0 = unused. Multiplied by the relaxation factor at k = K"}},
          [](const Params& p) { return std::make_unique<Distance>(p); }};
}

}  // namespace mimic
