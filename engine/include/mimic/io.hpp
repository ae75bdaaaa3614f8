#pragma once
// Reading inputs and writing outputs. Every reader throws InputError("<file>: <problem>").
#include <string>
#include <vector>

#include "mimic/base_points.hpp"
#include "mimic/mesh.hpp"
#include "mimic/target.hpp"

namespace mimic {

// What a reader accepts before it allocates (README, "Limits"): a header or a file that claims
// more is refused with InputError, so a lying or corrupt file cannot exhaust memory.
inline constexpr long kMaxVertices = 50'000'000;     // mesh vertices and cloud points
inline constexpr long kMaxFaces = 100'000'000;       // mesh faces
inline constexpr long kMaxBasePoints = 100'000;      // rows of a base-point file
inline constexpr long long kMaxMeshFileBytes = 4LL << 30;  // an OBJ or XYZ is read whole: 4 GiB

// Any triangle mesh OpenMesh reads (OBJ, PLY, OFF, STL, OM). Rejects empty meshes, non-finite
// coordinates and meshes without faces.
Mesh read_mesh(const std::string& path);

// A point cloud (PLY ascii/binary with x y z [nx ny nz]; .xyz/.txt lines "x y z [nx ny nz]")
// or a mesh (.obj .off .stl .om, or a PLY with faces). Normals are estimated where absent,
// oriented toward the origin (the sensor, for clouds in camera coordinates).
Target read_target(const std::string& path);
// Only the points of such a file (#n by 3), without normals or index: ground truths, say.
Points read_points(const std::string& path);

// Reference base points: lines "i name vertex x y z", or "x y z", or one vertex id. A position
// that is not on a vertex of F (within 1e-6 of its bounding-box diagonal) is a fixed anchor.
// Target base points: "i name vertex visible x y z" (NaN or visible = 0: missing), or "x y z".
// '#' starts a comment.
void read_reference_base(const std::string& path, const Mesh& F, BasePoints& out);
// With `pixels`, rows "u v" are accepted and stored there (#L by 2, NaN elsewhere) for the
// caller to look up in a depth image; their 3D points stay NaN.
void read_target_base(const std::string& path, BasePoints& out, Eigen::MatrixX2d* pixels = nullptr);

// Writes all-or-nothing: each file goes to "<path>.tmp" first and is renamed on commit();
// if the batch is destroyed uncommitted, the temporary files are removed.
class OutputBatch {
 public:
  ~OutputBatch();
  void mesh(const std::string& path, const Mesh& topology, const Points& positions);
  void text(const std::string& path, const std::string& content);
  // For a writer of its own: the temporary path to write `path`'s content to.
  std::string file(const std::string& path);
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> files_;  // tmp, final
  bool committed_ = false;
};

// File name extension, lower case, with the dot (".obj"); "" if none.
std::string extension(const std::string& path);

}  // namespace mimic
