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
// Reference base points as read_reference_base reads them back: `header` as '#' lines, then per
// point "i name vertex x y z" (the vertex's position, `positions` row i), or, where vertex[i]
// is -1, "nan nan nan  # i name: not found" (the row keeps its place: a base point is its row).
std::string reference_base_text(const std::vector<std::string>& names, const std::vector<int>& vertex,
                                const Points& positions, const std::string& header);

}  // namespace mimic
