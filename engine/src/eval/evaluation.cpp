// eval: the measures of `mimic eval` and `mimic bench`, defined once.
#include "mimic/eval/evaluation.hpp"
#include "mimic/geometry/crossings.hpp"

#include <algorithm>
#include <numeric>

#include "mimic/core/error.hpp"
#include "mimic/geometry/surface_distance.hpp"

namespace mimic {

std::vector<int> face_subset(int face_vertices, int n_vertices, const std::string& option) {
  if (face_vertices < 0) face_vertices = n_vertices == kIctVertices ? kIctNarrowFaceVertices : 0;
  if (face_vertices > n_vertices)
    throw InputError(option + " " + std::to_string(face_vertices) + ": the mesh has " + std::to_string(n_vertices) +
                     " vertices");
  std::vector<int> ids(face_vertices);
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

ShapeError shape_error(const Points& R, const Points& G, const std::vector<int>& face) {
  ShapeError s;
  s.all = shape_error_stats(R, G);
  if (!face.empty()) s.face = shape_error_stats(R, G, &face);
  return s;
}

Evaluation evaluate(const Mesh& topology, const Points& R, const Points& G, const Points* F, const Target* T,
                    double moving_threshold, const std::vector<int>& face) {
  Evaluation e;
  const Triangles faces = topology.faces();
  e.all = error_stats(R, G);
  e.rigid = rigid_error_stats(R, G);
  e.shape = shape_error(R, G, face);
  const Points& before = F ? *F : G;
  if (F) {
    e.shape_reference = shape_error(*F, G, face);
    const std::vector<int> moving = moving_vertices(*F, G, moving_threshold);
    e.moving_count = static_cast<int>(moving.size());
    e.moving = error_stats(R, G, &moving);
  }
  if (T) e.fit_rms = SurfaceDistance(topology, R).rms(T->points);
  e.flipped = count_flipped_triangles(faces, before, R);
  const auto in_r = self_intersecting_pairs(faces, R), in_ref = self_intersecting_pairs(faces, before);
  e.self_intersections = static_cast<int>(in_r.size());
  e.self_intersections_reference = static_cast<int>(in_ref.size());
  const OwnCrossings own(faces, in_ref);
  for (const auto& p : in_r) e.self_intersections_introduced += !own.allows(p);
  return e;
}

}  // namespace mimic
