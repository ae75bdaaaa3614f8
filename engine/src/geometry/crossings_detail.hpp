#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This header (engine-private): what the crossing tests and the surface measures share, and the
// bounding-volume hierarchy of the broad phase.
#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mimic/core/types.hpp"

namespace mimic::geometry_detail {

inline void check_faces(const Triangles& faces, const Points& positions) {
  if (faces.size() && (faces.minCoeff() < 0 || faces.maxCoeff() >= positions.rows()))
    throw std::invalid_argument("triangle vertex ids out of range (" + std::to_string(positions.rows()) +
                                " vertices)");
}

inline std::array<Vec3, 3> corners(const Triangles& faces, const Points& p, int f) {
  return {p.row(faces(f, 0)).transpose(), p.row(faces(f, 1)).transpose(), p.row(faces(f, 2)).transpose()};
}

// Whether the closed triangles s and t share a point, exactly (triangle_intersection.cpp).
bool triangles_meet(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t);

// ---- broad phase: a bounding-volume hierarchy over boxes ----------------------------------

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  void grow(const Vec3& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  void grow(const Box& b) { lo = lo.cwiseMin(b.lo), hi = hi.cwiseMax(b.hi); }
  // Closed boxes, compared exactly: touching triangles keep touching boxes.
  bool overlaps(const Box& b) const {
    return (lo.array() <= b.hi.array()).all() && (b.lo.array() <= hi.array()).all();
  }
};

// A bounding-volume hierarchy over boxes (median splits across the widest spread of their
// centres), searched against itself for the pairs of boxes that overlap.
class BoxTree {
 public:
  using NodePair = std::pair<int, int>;  // (a, a) stands for the pairs within node a

  explicit BoxTree(const std::vector<Box>& boxes) : order_(boxes.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    std::vector<Vec3> centres;
    centres.reserve(boxes.size());
    for (const Box& b : boxes) centres.push_back(0.5 * (b.lo + b.hi));
    nodes_.reserve(boxes.size());  // leaves hold 2 to kLeaf boxes: fewer nodes than boxes
    if (!boxes.empty()) build(0, static_cast<int>(boxes.size()), boxes, centres);
    // Leaves read their boxes in tree order, without indirection.
    sorted_.reserve(boxes.size());
    for (int id : order_) sorted_.push_back(boxes[id]);
  }

  // The same tree over new boxes (one per box given to the constructor, same order): the
  // hierarchy stays, each node's box is recomputed. Nodes come after their parent in nodes_,
  // so one pass from the back sees children first. Linear, and far cheaper than a rebuild.
  void refit(const std::vector<Box>& boxes) {
    for (size_t i = 0; i < order_.size(); ++i) sorted_[i] = boxes[order_[i]];
    for (int id = static_cast<int>(nodes_.size()) - 1; id >= 0; --id) {
      Node& n = nodes_[id];
      n.box = Box();
      if (n.left >= 0) {
        n.box = nodes_[n.left].box;
        n.box.grow(nodes_[n.right].box);
      } else {
        for (int i = n.first; i < n.first + n.count; ++i) n.box.grow(sorted_[i]);
      }
    }
  }

  // At least `pieces` node pairs (fewer when the tree runs out) that split the search: every
  // overlapping pair of boxes lies under exactly one of them. Independent of the thread count.
  std::vector<NodePair> split(size_t pieces) const {
    std::vector<NodePair> work;
    if (nodes_.empty()) return work;
    work.emplace_back(0, 0);
    for (bool grew = true; grew && work.size() < pieces;) {
      std::vector<NodePair> next;
      grew = false;
      for (const NodePair& p : work)
        if (is_leaf(p.first) && is_leaf(p.second)) {
          next.push_back(p);
        } else {
          expand(p, next);
          grew = true;
        }
      work.swap(next);
    }
    return work;
  }

  // Calls visit(i) for every box i that overlaps q.
  template <class Visit>
  void overlapping(const Box& q, Visit&& visit) const {
    if (nodes_.empty()) return;
    // Median splits halve the count, so the depth stays below 32 and so does the stack.
    std::array<int, 64> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& N = nodes_[stack[--top]];
      if (!N.box.overlaps(q)) continue;
      if (N.left >= 0) {
        stack[top++] = N.left;
        stack[top++] = N.right;
        continue;
      }
      for (int i = N.first; i < N.first + N.count; ++i)
        if (sorted_[i].overlaps(q)) visit(order_[i]);
    }
  }

  // Calls visit(i, j) once for every unordered pair of distinct overlapping boxes under `piece`
  // (box ids as given to the constructor, in no particular order within the pair).
  template <class Visit>
  void overlapping_pairs(const NodePair& piece, Visit&& visit) const {
    std::vector<NodePair> stack{piece};
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      if (!is_leaf(a) || !is_leaf(b)) {
        expand({a, b}, stack);
        continue;
      }
      const Node &A = nodes_[a], &B = nodes_[b];
      for (int i = A.first; i < A.first + A.count; ++i)
        for (int j = a == b ? i + 1 : B.first; j < B.first + B.count; ++j)
          if (sorted_[i].overlaps(sorted_[j])) visit(order_[i], order_[j]);
    }
  }

 private:
  static constexpr int kLeaf = 4;
  struct Node {
    Box box;
    int left = -1, right = -1;  // children; -1 in a leaf
    int first = 0, count = 0;   // the boxes under the node: order_[first, first + count)
  };
  bool is_leaf(int n) const { return nodes_[n].left < 0; }

  // Appends the child pairs of p whose boxes overlap; between them they hold every overlapping
  // pair of boxes under p. Splits the bigger node of a pair, a node's pairs into three.
  void expand(const NodePair& p, std::vector<NodePair>& out) const {
    const auto [a, b] = p;
    auto push = [&](int x, int y) {
      if (x == y || nodes_[x].box.overlaps(nodes_[y].box)) out.emplace_back(x, y);
    };
    const Node &A = nodes_[a], &B = nodes_[b];
    if (a == b) {
      push(A.left, A.left);
      push(A.left, A.right);
      push(A.right, A.right);
    } else if (!is_leaf(a) && (is_leaf(b) || A.count >= B.count)) {
      push(A.left, b);
      push(A.right, b);
    } else {
      push(a, B.left);
      push(a, B.right);
    }
  }

  // The node over order_[begin, end); returns its index.
  int build(int begin, int end, const std::vector<Box>& boxes, const std::vector<Vec3>& centres) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_[id].first = begin;
    nodes_[id].count = end - begin;
    if (end - begin <= kLeaf) {
      for (int i = begin; i < end; ++i) nodes_[id].box.grow(boxes[order_[i]]);
      return id;
    }
    Box spread;
    for (int i = begin; i < end; ++i) spread.grow(centres[order_[i]]);
    int axis;
    (spread.hi - spread.lo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) { return centres[a][axis] < centres[b][axis]; });
    const int left = build(begin, mid, boxes, centres), right = build(mid, end, boxes, centres);
    Node& n = nodes_[id];  // only now: building the children grew nodes_
    n.left = left;
    n.right = right;
    n.box = nodes_[left].box;
    n.box.grow(nodes_[right].box);
    return id;
  }

  std::vector<int> order_;   // box ids in tree order
  std::vector<Box> sorted_;  // their boxes, in tree order
  std::vector<Node> nodes_;  // the root first
};


}  // namespace mimic::geometry_detail
