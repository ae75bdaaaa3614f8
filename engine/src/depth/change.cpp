// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
#include "mimic/depth/change.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace mimic {

Eigen::VectorXd change_gate(const Mesh& F, const Points& R1, const Target& T, const Target& neutral, double reach,
                            const ChangeGateOptions& o) {
  const int nv = F.n_vertices();
  if (R1.rows() != nv) throw std::logic_error("change_gate: R1 is not F's size");
  Eigen::VectorXd w = Eigen::VectorXd::Ones(nv);
  if (!o.on() || T.size() == 0 || neutral.size() == 0) return w;
  const double h = neutral.spacing();
  if (!(h > 0) || !(o.moved > o.still)) return w;

  // Each expression point's distance from the neutral surface, along the neutral normal: a point
  // with no neutral point within 4 spacings shows what the neutral view did not (an open mouth).
  std::vector<double> off(T.size());
  const PointIndex& near = neutral.index();
#pragma omp parallel for schedule(static)
  for (int j = 0; j < T.size(); ++j) {
    const Vec3 p = T.points.row(j).transpose();
    const int q = near.nearest(p, 4 * h);
    off[j] = q < 0 ? std::numeric_limits<double>::infinity()
                   : std::abs(neutral.normals.row(q).dot(T.points.row(j) - neutral.points.row(q)));
  }
  auto ramp = [&](double d) { return std::clamp((d / h - o.still) / (o.moved - o.still), 0.0, 1.0); };

  // Per vertex, the median over the expression points nearest to where R1 puts it: one noisy
  // pixel should not decide.
  Eigen::VectorXd moved(nv);
  const PointIndex& at = T.index();
#pragma omp parallel for schedule(static)
  for (int v = 0; v < nv; ++v) {
    std::vector<int> ids;
    std::vector<double> dist;
    at.knn(R1.row(v).transpose(), 9, ids, dist);
    std::vector<double> d;
    for (size_t i = 0; i < ids.size(); ++i)
      if (dist[i] <= reach) d.push_back(off[ids[i]]);
    if (d.size() < 3) {
      moved[v] = 1.0;
      continue;
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    moved[v] = ramp(d[d.size() / 2]);
  }

  // Grow by `rings`, then low-pass (three equal columns through the one filter).
  if (o.rings > 0) {
#pragma omp parallel for schedule(dynamic, 256)
    for (int v = 0; v < nv; ++v) {
      double m = moved[v];
      for (int u : F.neighbourhood(v, o.rings)) m = std::max(m, moved[u]);
      w[v] = m;
    }
  } else {
    w = moved;
  }
  if (o.smooth > 0) {
    const LowPass low(F, o.smooth);
    Points x(nv, 3);
    x.col(0) = x.col(1) = x.col(2) = w;
    w = low.apply(x).col(0).cwiseMax(0.0).cwiseMin(1.0);
  }
  return w;
}

}  // namespace mimic
