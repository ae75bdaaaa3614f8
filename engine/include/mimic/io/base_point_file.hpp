#pragma once
// io: reading and writing files, one file per format. Every reader throws InputError("<file>: <problem>").
// This header: base-point files.
#include <string>

#include "mimic/geometry/base_points.hpp"
#include "mimic/geometry/mesh.hpp"

namespace mimic {

// Reference base points: lines "i name vertex x y z", or "x y z", or one vertex id. A position
// that is not on a vertex of F (within 1e-6 of its bounding-box diagonal) is a fixed anchor.
// Target base points: "i name vertex visible x y z" (NaN or visible = 0: missing), or "x y z".
// '#' starts a comment.
void read_reference_base(const std::string& path, const Mesh& F, BasePoints& out);
// With `pixels`, rows "u v" are accepted and stored there (#L by 2, NaN elsewhere) for the
// caller to look up in a depth image; their 3D points stay NaN.
void read_target_base(const std::string& path, BasePoints& out, Eigen::MatrixX2d* pixels = nullptr);

}  // namespace mimic
