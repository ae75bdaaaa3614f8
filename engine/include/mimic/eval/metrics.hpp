#pragma once
// eval: the measures of `mimic eval` and `mimic bench`, defined once.
// statistics, flips and topology checks (DESIGN.md, "How results are judged").
//
// Position sets are #V by 3 `Points` of one topology: row i is vertex i of every mesh compared.
// Distances are in world units, the meshes' own (the face data is in metres; converting to mm is
// the caller's job). The fit of R to the target points is SurfaceDistance::rms
// (surface_distance.hpp); it is not repeated here. Position sets of different sizes and vertex
// ids out of range are the caller's bug (std::invalid_argument); files of different topology are
// the user's (check_same_topology).
#include <string>
#include <utility>
#include <vector>

#include "mimic/geometry/mesh.hpp"
#include "mimic/core/types.hpp"
#include "mimic/geometry/flips.hpp"  // a surface measure, also the guard's

namespace mimic {

// ---- ground-truth error ------------------------------------------------------------------

// Statistics of the per-vertex distances d_i = |R_i - G_i|, world units.
struct ErrorStats {
  double mean = 0.0;
  double p95 = 0.0;  // 95th percentile, linear between order statistics (numpy's default)
  double max = 0.0;
  double rms = 0.0;  // sqrt(mean of d_i^2)
  int count = 0;     // vertices measured; every field is 0 when none
};

// Over all vertices, or over the vertex ids `subset` (a duplicate id counts twice).
ErrorStats error_stats(const Points& R, const Points& G, const std::vector<int>* subset = nullptr);

// What an alignment of R onto G forgives: rotation and translation (rigid), or those and one
// uniform scale (similarity).
enum class Motion { rigid, similarity };

// R moved by the motion of that kind that best fits it onto G in the least-squares sense over
// the vertex ids `fit` (all vertices when null; R unchanged when empty):
// umeyama(R, G, motion == Motion::similarity).
Points aligned(const Points& R, const Points& G, const std::vector<int>* fit, Motion motion);
inline Points rigidly_aligned(const Points& R, const Points& G, const std::vector<int>* fit = nullptr) {
  return aligned(R, G, fit, Motion::rigid);
}

// error_stats after the best fit of R onto G over the same vertices: what is left once the
// motion is forgiven, so rms never exceeds error_stats(R, G, subset).rms. For the pose of the
// whole face and statistics of a region S, compose instead:
// error_stats(rigidly_aligned(R, G), G, &S).
ErrorStats aligned_error_stats(const Points& R, const Points& G, const std::vector<int>* subset, Motion motion);
inline ErrorStats rigid_error_stats(const Points& R, const Points& G, const std::vector<int>* subset = nullptr) {
  return aligned_error_stats(R, G, subset, Motion::rigid);
}
// The shape error: after the best similarity (Umeyama with scale) over the same vertices, so
// neither where R sits nor its size counts, only its shape. A fit's pose comes from the base
// points and its size from B's; judged raw, a fit can beat doing nothing by its pose alone.
inline ErrorStats shape_error_stats(const Points& R, const Points& G, const std::vector<int>* subset = nullptr) {
  return aligned_error_stats(R, G, subset, Motion::similarity);
}

// Ids, ascending, of the vertices with |G_i - F_i| > threshold (world units; 0.001 for 1 mm on
// the face data): the vertices the expression moves.
std::vector<int> moving_vertices(const Points& F, const Points& G, double threshold);

// ---- inputs ------------------------------------------------------------------------------

// Throws InputError("<b_name>: ...", naming a_name too) unless `a` and `b` have the same vertex
// count and the same faces in the same order, each with the same vertices in the same cyclic
// order (a face may start at another of its vertices; a reversed face differs).
void check_same_topology(const Mesh& a, const std::string& a_name, const Mesh& b, const std::string& b_name);

}  // namespace mimic
