#include "mimic/evaluation.hpp"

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
  e.self_intersections = count_self_intersections(faces, R);
  e.self_intersections_reference = count_self_intersections(faces, before);
  return e;
}

}  // namespace mimic
