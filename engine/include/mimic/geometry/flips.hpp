#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This header: triangles that turned over between two shapes of one topology (#V by 3 each).
#include <vector>

#include "mimic/core/types.hpp"

namespace mimic {

struct FlipOptions {
  // A triangle of R whose height is at most this fraction of its longest edge has collapsed
  // (to a segment or a point) and lost its orientation: it counts as flipped. Numerically
  // collinear only, far below any sliver a deformation leaves intact.
  double collapse_ratio = 1e-12;
};

// Ids, ascending, of the triangles whose normal in R turned by more than 90 degrees from F
// (dot of the face normals < 0), plus those collapsed in R (see FlipOptions). A triangle already
// collapsed in F has no orientation to lose and never counts. F and R: #V by 3 positions.
std::vector<int> flipped_triangles(const Triangles& faces, const Points& F, const Points& R,
                                   const FlipOptions& options = {});
inline int count_flipped_triangles(const Triangles& faces, const Points& F, const Points& R,
                                   const FlipOptions& options = {}) {
  return static_cast<int>(flipped_triangles(faces, F, R, options).size());
}

}  // namespace mimic
