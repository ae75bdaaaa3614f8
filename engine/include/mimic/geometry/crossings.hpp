#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This header: where a surface crosses itself, exactly, with broad phases for a run of shapes.
// positions: #V by 3; faces: #F by 3 vertex ids.
#include <memory>
#include <utility>
#include <vector>

#include "mimic/core/types.hpp"

namespace mimic {

// Whether the closed triangles (a0, a1, a2) and (b0, b1, b2) share a point. Exact for double
// input (barring overflow and underflow, far outside mesh coordinates): touching counts, and
// coplanar and degenerate (segment or point) triangles are handled. Every decision is the sign of
// an orientation determinant, evaluated exactly wherever floating point cannot vouch for it.
bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                         const Vec3& b2);

// The pairs (i, j), i < j, sorted, of triangles that intersect (triangles_intersect) although
// they share no vertex id; triangles sharing a vertex or an edge are never tested. Broad phase:
// a bounding-volume hierarchy over the triangles' boxes, searched against itself in parallel
// (OpenMP); the result does not depend on the thread count. positions: #V by 3.
std::vector<std::pair<int, int>> self_intersecting_pairs(const Triangles& faces, const Points& positions);
// The pairs of self_intersecting_pairs(faces, positions) with at least one triangle in `subset`,
// sorted the same way, at a cost that grows with the subset rather than the mesh: after some
// vertices moved, the pairs involving the triangles they touch are all that can have changed.
// subset: triangle ids in any order, repeats allowed (out of range: std::invalid_argument).
std::vector<std::pair<int, int>> self_intersecting_pairs_involving(const Triangles& faces, const Points& positions,
                                                                   const std::vector<int>& subset);
inline int count_self_intersections(const Triangles& faces, const Points& positions) {
  return static_cast<int>(self_intersecting_pairs(faces, positions).size());
}

// The triangles around each vertex: those of v are face[start[v]] to face[start[v + 1] - 1],
// in increasing order. n_vertices: at least the largest id in `faces` plus one.
struct VertexFaces {
  std::vector<int> start, face;
  VertexFaces(const Triangles& faces, int n_vertices);
};

// Which crossings of a deformed F are F's own. Where F passes through itself (the ICT meshes'
// closed lips are pressed into each other, 30 to 415 triangle pairs per identity), the smallest
// change of shape changes which triangles of the two sheets cross, not whether they do: on the
// shared video s07 (A = id7) a rest frame 0.1 mm from F crossed in 127 pairs F does not, and the
// truth's own smile in 37. A pair is F's own where each of its triangles lies within `rings`
// rings (triangles sharing a corner, ring after ring) of one side of a pair F has: at 2 rings
// every crossing of the truth's frames of s07 but 4 is. A crossing anywhere else (the lids, two
// sheets that do not meet in F) is new. The guard, untangle and the benches' count agree on it.
class OwnCrossings {
 public:
  static constexpr int kRings = 2;
  OwnCrossings() = default;  // a mesh with none: every crossing is new
  // own: F's intersecting pairs (self_intersecting_pairs of F), sorted.
  OwnCrossings(const Triangles& faces, std::vector<std::pair<int, int>> own, int rings = kRings);
  bool allows(const std::pair<int, int>& pair) const;  // (i, j), i < j
  const std::vector<std::pair<int, int>>& pairs() const { return own_; }

 private:
  std::vector<std::pair<int, int>> own_;
  // Per triangle t, from start_[t] to start_[t + 1] in near_, sorted: 2k + s for each own pair
  // k whose side s (0: first, 1: second) t lies near. Empty where F has no crossing.
  std::vector<int> start_, near_;
};

// The broad phase of the two searches above, built once for a topology and refitted to each
// new shape: the hierarchy stays, only its boxes are recomputed (linear in the triangles). For
// a run of shapes that differ by a deformation, as the guard's rounds and a fit's iterations
// are, that replaces a rebuild per shape. Results are those of the functions above.
class TriangleTree {
 public:
  TriangleTree(const Triangles& faces, const Points& positions);  // the tree's layout follows `positions`
  ~TriangleTree();
  std::vector<std::pair<int, int>> pairs(const Points& positions);  // self_intersecting_pairs
  std::vector<std::pair<int, int>> pairs_involving(const Points& positions, const std::vector<int>& subset);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The broad phase of a run of rounds in which few triangles move at a time (the guard's and
// untangle's rounds after the first): a round costs what moved, not the mesh, where refitting
// TriangleTree costs the mesh's size every round. A hierarchy over every triangle on the shape
// it starts from stays as built; a triangle that moves leaves it for a second hierarchy, over
// the moved triangles alone, refitted as they move on, with those new to it in a small third one
// (rebuilt each move, merged into the second when it grows past a quarter of it). Results are
// those of pairs_involving.
class MovingTriangles {
 public:
  MovingTriangles(const Triangles& faces, const Points& positions);
  ~MovingTriangles();
  // The triangles in `changed` now have their corners in `positions`.
  void move(const Points& positions, const std::vector<int>& changed);
  // The crossing pairs (i, j), i < j, sorted, with at least one triangle in `changed` (moved to
  // `positions` already); no repeats in `changed`.
  std::vector<std::pair<int, int>> pairs_involving(const Points& positions, const std::vector<int>& changed);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic
