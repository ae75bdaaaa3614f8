#pragma once
// io: reading and writing files, one file per format. Every reader throws InputError("<file>: <problem>").
// This header: meshes, point clouds and point sets.
#include <string>

#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic {

// What a reader accepts before it allocates (docs/bad-input.md): a header or a file that claims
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

// File name extension, lower case, with the dot (".obj"); "" if none.
std::string extension(const std::string& path);

}  // namespace mimic
