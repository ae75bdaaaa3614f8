// `one_to_one`: limits how many pairs a vertex keeps. The scheduler moves a vertex toward the
// mean of the targets of all its kept pairs; this filter decides which of them enter that mean.
//
// keep=best: one pair per vertex, the one of least Pair::error (ties: the earlier pair). With
//   per_target, also one pair per target point: pairs are taken greedily in order of error and
//   one is kept only if neither its vertex nor its target point is taken yet, so a vertex whose
//   best target went to a better pair still gets its next best.
// keep=average: a filter can only keep or reject, and the scheduler already averages, so
//   "average" means making that average robust. Of a vertex's pairs, keep those whose target lies
//   within `spread` times the median distance of the vertex's targets from their componentwise
//   median; the rest are outliers (a point on the other lip, off the mesh's border, across a
//   depth jump) that would drag the mean. With 1 or 2 pairs there is no majority to go by, and
//   all are kept. With per_target, each target point first keeps only its best pair.
// Pair::error is compared only among the pairs of one strategy, so its unit does not matter.
#include <algorithm>
#include <numeric>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

// The median of v (reordered); for an even count, the mean of the two middle values.
double median(std::vector<double>& v) {
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  if (v.size() % 2) return v[h];
  return 0.5 * (v[h] + *std::max_element(v.begin(), v.begin() + h));
}

class OneToOne final : public PairFilter {
 public:
  explicit OneToOne(const Params& p)
      : average_(p.get_string("keep") == "average"),
        per_target_(p.get_bool("per_target")),
        spread_(p.get_double("spread")) {
    if (!(spread_ >= 0)) throw InputError("one_to_one: spread must be >= 0");
  }

  void reject(const Mesh& R, const Target& T, const IterationContext&, const std::vector<Pair>& pairs,
              std::vector<char>& keep) override {
    if (average_) {
      if (per_target_) greedy(pairs, keep, false, true);
      trim_per_vertex(R, T, pairs, keep);
    } else {
      greedy(pairs, keep, true, per_target_);
    }
  }

 private:
  // Greedy in order of (error, index): a pair is kept if none of the keys it holds (its vertex
  // with by_vertex, its target point with by_target) is taken yet by a better pair.
  static void greedy(const std::vector<Pair>& pairs, std::vector<char>& keep, bool by_vertex, bool by_target) {
    std::vector<int> order;
    int nv = 0, nt = 0;
    for (int i = 0; i < static_cast<int>(pairs.size()); ++i)
      if (keep[i]) {
        order.push_back(i);
        nv = std::max(nv, pairs[i].vertex + 1);
        nt = std::max(nt, pairs[i].target + 1);
      }
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return pairs[a].error < pairs[b].error || (pairs[a].error == pairs[b].error && a < b);
    });
    std::vector<char> vertex_taken(by_vertex ? nv : 0, 0), target_taken(by_target ? nt : 0, 0);
    for (int i : order) {
      const Pair& p = pairs[i];
      if ((by_vertex && vertex_taken[p.vertex]) || (by_target && target_taken[p.target])) {
        keep[i] = 0;
        continue;
      }
      if (by_vertex) vertex_taken[p.vertex] = 1;
      if (by_target) target_taken[p.target] = 1;
    }
  }

  void trim_per_vertex(const Mesh& R, const Target& T, const std::vector<Pair>& pairs,
                       std::vector<char>& keep) const {
    // Kept pairs grouped by vertex, in pair order within a group (a counting sort).
    const int nv = R.n_vertices();
    std::vector<int> start(nv + 1, 0);
    for (size_t i = 0; i < pairs.size(); ++i)
      if (keep[i]) ++start[pairs[i].vertex + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int> fill(start.begin(), start.end() - 1), members(start[nv]);
    for (int i = 0; i < static_cast<int>(pairs.size()); ++i)
      if (keep[i]) members[fill[pairs[i].vertex]++] = i;

    std::vector<double> coord, radius;
    for (int v = 0; v < nv; ++v) {
      const int b = start[v], e = start[v + 1];
      if (e - b < 3) continue;
      Vec3 centre;
      for (int c = 0; c < 3; ++c) {
        coord.clear();
        for (int m = b; m < e; ++m) coord.push_back(T.points(pairs[members[m]].target, c));
        centre[c] = median(coord);
      }
      radius.clear();
      for (int m = b; m < e; ++m) radius.push_back((T.points.row(pairs[members[m]].target).transpose() - centre).norm());
      std::vector<double> tmp = radius;
      const double bound = spread_ * median(tmp);
      for (int m = b; m < e; ++m)
        if (radius[m - b] > bound) keep[members[m]] = 0;
    }
  }

  bool average_, per_target_;
  double spread_;
};

}  // namespace

StrategyInfo<PairFilter> one_to_one_info() {
  return {"one_to_one",
          "at most one pair per vertex (best), or only the pairs of a vertex near its targets' "
          "median (average)",
          {{"keep", ParamType::Choice, "best",
            "best: keep each vertex's pair of least error; average: keep each vertex's pairs whose "
            "target is within `spread` median distances of the median of its targets, for the "
            "scheduler to average",
            {"best", "average"}},
           {"per_target", ParamType::Bool, "false",
            "also at most one pair per target point (for direction=both style inputs)"},
           {"spread", ParamType::Double, "3",
            "dimensionless, keep=average only: a target farther than spread times the median "
            "distance of the vertex's targets from their median is an outlier"}},
          [](const Params& p) { return std::make_unique<OneToOne>(p); }};
}

}  // namespace mimic
