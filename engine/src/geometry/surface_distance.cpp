// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
#include "mimic/geometry/surface_distance.hpp"

#include <cmath>
#include <limits>

namespace mimic {

// Ericson, Real-Time Collision Detection, 5.1.5: closest point on a triangle by Voronoi regions.
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

SurfaceDistance::SurfaceDistance(const Mesh& mesh, const Points& positions, int candidates)
    : mesh_(mesh), pos_(positions), index_(positions), candidates_(candidates) {}

double SurfaceDistance::distance(const Vec3& q) const {
  std::vector<int> ids;
  std::vector<double> d;
  index_.knn(q, candidates_, ids, d);
  if (ids.empty()) return std::numeric_limits<double>::infinity();
  double best = d[0];
  const auto& m = mesh_.openmesh();
  for (int v : ids)
    for (auto fh : m.vf_range(m.vertex_handle(v))) {
      Vec3 c[3];
      int i = 0;
      for (auto vh : m.fv_range(fh)) c[i++] = pos_.row(vh.idx()).transpose();
      best = std::min(best, point_triangle_distance(q, c[0], c[1], c[2]));
    }
  return best;
}

double SurfaceDistance::rms(const Points& q) const {
  if (q.rows() == 0) return 0.0;
  // Summed in one order whatever the thread count: a reduction's partial sums would round
  // differently with 1 and 2 threads, and the report would differ in its last digits.
  Eigen::VectorXd d2(q.rows());
#pragma omp parallel for schedule(static)
  for (int j = 0; j < static_cast<int>(q.rows()); ++j) d2[j] = std::pow(distance(q.row(j).transpose()), 2);
  return std::sqrt(d2.sum() / static_cast<double>(q.rows()));
}

}  // namespace mimic
