#pragma once
// eval: the measures of `mimic eval` and `mimic bench`, defined once.
// What `mimic eval` and `mimic bench` report for one result R against a ground truth G.
#include <limits>
#include <string>
#include <vector>

#include "mimic/eval/metrics.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic {

// The ICT Face Model's topology, which the shared face cases use (case.json: mesh_vertices).
inline constexpr int kIctVertices = 9409;
// Its narrow face: vertex ids 0..6705 (../shared/data/faces/README.md). The model numbers the
// face first; the rest is the scalp, the ears, the neck and the back of the head, which a depth
// camera in front of the person barely sees and the base points do not reach, so a shape
// measure over them says little about the fit. case.json's *_narrow_face baselines use this
// range without stating it, hence a constant here, which --face-vertices overrides.
inline constexpr int kIctNarrowFaceVertices = 6706;

// The face subset of a mesh of `n_vertices`: ids 0..face_vertices - 1 where face_vertices >= 0
// was given (0: none; more than the mesh has: InputError naming `option`); where it was not
// (face_vertices < 0), the ICT narrow face on a mesh of the ICT topology and none otherwise.
std::vector<int> face_subset(int face_vertices, int n_vertices, const std::string& option);

// The shape of R against G's (shape_error_stats): over every vertex, aligned on every vertex,
// and over the face subset, aligned on it alone (face.count == 0 without one).
struct ShapeError {
  ErrorStats all, face;
};
ShapeError shape_error(const Points& R, const Points& G, const std::vector<int>& face);

struct Evaluation {
  ErrorStats all;     // |R - G| over every vertex
  ErrorStats rigid;   // the same after the best rigid alignment of R onto G
  ShapeError shape;   // the same after the best similarity alignment (over all, over the face)
  ShapeError shape_reference;  // doing nothing: F in R's place (needs F)
  ErrorStats moving;  // over the vertices where |G - F| > moving_threshold (needs F)
  int moving_count = 0;
  double fit_rms = std::numeric_limits<double>::quiet_NaN();  // target points -> R (needs T)
  int flipped = 0;             // triangles of R flipped against F (against G without F)
  int self_intersections = 0;  // intersecting pairs of non-adjacent triangles in R
  int self_intersections_reference = 0;  // the same in F (or G)
  int self_intersections_introduced = 0;  // pairs that intersect in R and are not F's (or G's) own (OwnCrossings)
};

// R, G, F: #V by 3 positions of `topology`'s mesh, world units. F and T may be null; `face`
// (vertex ids, see face_subset) may be empty.
Evaluation evaluate(const Mesh& topology, const Points& R, const Points& G, const Points* F, const Target* T,
                    double moving_threshold, const std::vector<int>& face = {});

}  // namespace mimic
