#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// Distance from points to a triangle surface: nearest vertices by kd-tree, then exact
// point-triangle distance over their one-rings. Exact wherever the closest surface point lies
// in a triangle touching one of the `candidates` nearest vertices (the usual case on meshes of
// even density).
#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/point_index.hpp"

namespace mimic {

class SurfaceDistance {
 public:
  // Snapshot of `mesh` at `positions` (#V by 3).
  SurfaceDistance(const Mesh& mesh, const Points& positions, int candidates = 4);
  double distance(const Vec3& q) const;
  // RMS over all rows of `q`, world units.
  double rms(const Points& q) const;

 private:
  const Mesh& mesh_;
  Points pos_;
  PointIndex index_;
  int candidates_;
};

// Exact distance from p to triangle (a, b, c).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace mimic
