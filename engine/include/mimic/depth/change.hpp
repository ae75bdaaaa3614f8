#pragma once
// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
// Where B's face changed from its neutral view to an expression's. Two fits of the same skin
// never agree exactly: depth noise, and base points that a detector put a few millimetres off in
// each view, leave R1 - R0 a millimetre or more where B did not move at all. On A, that is worse
// than leaving A's skin as it is wherever the expression is small (a blink, a brow raise), so a
// transfer adds the two fits' difference only where the depth says B's surface moved.
#include <Eigen/Core>

#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic {

struct ChangeGateOptions {
  // In point spacings of the neutral view (Target::spacing(), about a millimetre on a face a
  // metre from a VGA camera): an expression point within `still` of the neutral surface (along
  // its normal) has not moved, one `moved` or more off it has; linear between. still <= 0: off.
  double still = 0.0, moved = 3.0;
  // The moved region then grows by `rings` rings of F, and is low-passed over `smooth` mean
  // edges: skin around a part that moves is stretched by it, though its depth barely changes.
  int rings = 4;
  double smooth = 2.0;
  bool on() const { return still > 0; }
};

// Per vertex of F (#V), a weight in [0, 1]: how far B's surface moved where R1 (the
// expression's fit, #V by 3, F's frame) puts the vertex, read from the expression view T and the
// neutral view `neutral` (both in F's frame, with normals). 1 where T does not see the vertex
// within `reach` (world units): nothing says it did not move.
Eigen::VectorXd change_gate(const Mesh& F, const Points& R1, const Target& T, const Target& neutral, double reach,
                            const ChangeGateOptions& options);

}  // namespace mimic
