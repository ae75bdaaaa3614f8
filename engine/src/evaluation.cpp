#include "mimic/evaluation.hpp"

#include <algorithm>

#include "mimic/surface_distance.hpp"

namespace mimic {

Evaluation evaluate(const Mesh& topology, const Points& R, const Points& G, const Points* F, const Target* T,
                    double moving_threshold) {
  Evaluation e;
  const Triangles faces = topology.faces();
  e.all = error_stats(R, G);
  e.rigid = rigid_error_stats(R, G);
  const Points& before = F ? *F : G;
  if (F) {
    const std::vector<int> moving = moving_vertices(*F, G, moving_threshold);
    e.moving_count = static_cast<int>(moving.size());
    e.moving = error_stats(R, G, &moving);
  }
  if (T) e.fit_rms = SurfaceDistance(topology, R).rms(T->points);
  e.flipped = count_flipped_triangles(faces, before, R);
  const auto in_r = self_intersecting_pairs(faces, R), in_ref = self_intersecting_pairs(faces, before);
  e.self_intersections = static_cast<int>(in_r.size());
  e.self_intersections_reference = static_cast<int>(in_ref.size());
  for (const auto& p : in_r)  // both lists are sorted
    e.self_intersections_introduced += !std::binary_search(in_ref.begin(), in_ref.end(), p);
  return e;
}

}  // namespace mimic
