// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This file: the self-intersection searches and their broad phases.
#include "mimic/geometry/crossings.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>
#include <utility>

#include "geometry/crossings_detail.hpp"

namespace mimic {

using namespace geometry_detail;

namespace {

std::vector<Box> triangle_boxes(const Triangles& faces, const Points& positions) {
  std::vector<Box> boxes(faces.rows());
  for (int f = 0; f < static_cast<int>(faces.rows()); ++f)
    for (int k = 0; k < 3; ++k) boxes[f].grow(positions.row(faces(f, k)).transpose());
  return boxes;
}

// The pair counts: the triangles meet although they share no vertex id. Both searches below
// decide with this one test, so they agree on every pair.
bool crossing(const Triangles& faces, const Points& positions, int f, int g) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (faces(f, i) == faces(g, j)) return false;
  return triangles_meet(corners(faces, positions, f), corners(faces, positions, g));
}

// Runs search(k, out) for every k in [0, count), in parallel if `parallel`, one k at a time for
// dynamic balance, each thread appending pairs (i, j), i < j, to its own out. Sorted, so the
// result does not depend on the order the threads finish in.
template <class Search>
std::vector<std::pair<int, int>> pairs_in_parallel(int count, bool parallel, Search&& search) {
  std::vector<std::pair<int, int>> pairs;
#pragma omp parallel if (parallel)
  {
    std::vector<std::pair<int, int>> mine;
#pragma omp for schedule(dynamic, 1) nowait
    for (int k = 0; k < count; ++k) search(k, mine);
#pragma omp critical
    pairs.insert(pairs.end(), mine.begin(), mine.end());
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace

std::vector<std::pair<int, int>> self_intersecting_pairs(const Triangles& faces, const Points& positions) {
  check_faces(faces, positions);
  const BoxTree tree(triangle_boxes(faces, positions));
  const auto work = tree.split(256);  // many more pieces than threads, for dynamic balance
  return pairs_in_parallel(static_cast<int>(work.size()), true, [&](int k, auto& out) {
    tree.overlapping_pairs(work[k], [&](int f, int g) {
      if (crossing(faces, positions, f, g)) out.emplace_back(std::min(f, g), std::max(f, g));
    });
  });
}

namespace {
// 1 for the triangles in `subset` (ids into n triangles); std::invalid_argument on an id out of range.
std::vector<char> subset_mask(const std::vector<int>& subset, int n) {
  std::vector<char> in_subset(n, 0);
  for (int f : subset) {
    if (f < 0 || f >= n)
      throw std::invalid_argument("triangle id " + std::to_string(f) + " out of range (" + std::to_string(n) +
                                  " triangles)");
    in_subset[f] = 1;
  }
  return in_subset;
}
}  // namespace

std::vector<std::pair<int, int>> self_intersecting_pairs_involving(const Triangles& faces, const Points& positions,
                                                                   const std::vector<int>& subset) {
  check_faces(faces, positions);
  const int n = static_cast<int>(faces.rows());
  const std::vector<char> in_subset = subset_mask(subset, n);
  const std::vector<Box> boxes = triangle_boxes(faces, positions);
  std::vector<int> inside, outside;
  std::vector<Box> inside_boxes;
  for (int f = 0; f < n; ++f)
    if (in_subset[f]) inside.push_back(f), inside_boxes.push_back(boxes[f]);
    else outside.push_back(f);
  if (inside.empty()) return {};
  // A hierarchy over the subset alone: searched against itself for the pairs within the subset
  // (as fast as the full search when the subset is everything), and with each outside
  // triangle's box for the pairs across (one box test at the root for a triangle far away).
  const BoxTree tree(inside_boxes);
  const auto work = tree.split(256);
  const int nw = static_cast<int>(work.size()), kBlock = 256;  // outside triangles per work item
  const int blocks = (static_cast<int>(outside.size()) + kBlock - 1) / kBlock;
  // Threads pay off from about a millisecond of work; a small subset takes less than that
  // (and waking a thread can cost more on a busy machine).
  const bool parallel = inside.size() >= 1000;
  return pairs_in_parallel(nw + blocks, parallel, [&](int k, auto& out) {
    auto test = [&](int f, int g) {
      if (crossing(faces, positions, f, g)) out.emplace_back(std::min(f, g), std::max(f, g));
    };
    if (k < nw) {
      tree.overlapping_pairs(work[k], [&](int i, int j) { test(inside[i], inside[j]); });
      return;
    }
    const int end = std::min((k - nw + 1) * kBlock, static_cast<int>(outside.size()));
    for (int b = (k - nw) * kBlock; b < end; ++b)
      tree.overlapping(boxes[outside[b]], [&](int i) { test(inside[i], outside[b]); });
  });
}

struct TriangleTree::Impl {
  Triangles faces;
  BoxTree tree;
  Impl(const Triangles& f, const std::vector<Box>& boxes) : faces(f), tree(boxes) {}
};

TriangleTree::TriangleTree(const Triangles& faces, const Points& positions) {
  check_faces(faces, positions);
  impl_ = std::make_unique<Impl>(faces, triangle_boxes(faces, positions));
}
TriangleTree::~TriangleTree() = default;

std::vector<std::pair<int, int>> TriangleTree::pairs(const Points& positions) {
  const Triangles& faces = impl_->faces;
  check_faces(faces, positions);
  impl_->tree.refit(triangle_boxes(faces, positions));
  const BoxTree& tree = impl_->tree;
  const auto work = tree.split(256);
  return pairs_in_parallel(static_cast<int>(work.size()), true, [&](int k, auto& out) {
    tree.overlapping_pairs(work[k], [&](int f, int g) {
      if (crossing(faces, positions, f, g)) out.emplace_back(std::min(f, g), std::max(f, g));
    });
  });
}

std::vector<std::pair<int, int>> TriangleTree::pairs_involving(const Points& positions,
                                                               const std::vector<int>& subset) {
  const Triangles& faces = impl_->faces;
  check_faces(faces, positions);
  const int n = static_cast<int>(faces.rows());
  const std::vector<char> in_subset = subset_mask(subset, n);
  std::vector<int> inside;
  for (int f = 0; f < n; ++f)
    if (in_subset[f]) inside.push_back(f);
  const std::vector<Box> boxes = triangle_boxes(faces, positions);
  impl_->tree.refit(boxes);
  const BoxTree& tree = impl_->tree;
  // Each triangle of the subset against the tree; a pair within the subset is tested once.
  constexpr int kBlock = 64;
  const int blocks = (static_cast<int>(inside.size()) + kBlock - 1) / kBlock;
  return pairs_in_parallel(blocks, inside.size() >= 1000, [&](int k, auto& out) {
    const int end = std::min((k + 1) * kBlock, static_cast<int>(inside.size()));
    for (int i = k * kBlock; i < end; ++i) {
      const int f = inside[i];
      tree.overlapping(boxes[f], [&](int g) {
        if (g == f || (in_subset[g] && g < f)) return;
        if (crossing(faces, positions, f, g)) out.emplace_back(std::min(f, g), std::max(f, g));
      });
    }
  });
}

struct MovingTriangles::Impl {
  Triangles faces;
  std::vector<Box> boxes;         // each triangle's box now
  BoxTree still;                  // every triangle, on the shape they started from
  // The moved triangles, on their boxes now: the first `built` of `moved` in `moving` (refitted
  // as they move on), the rest in `recent` (rebuilt, small). An untangle round moves the same
  // few thousand triangles again and again, and rebuilding the tree of all of them every round
  // was a sixth of a fit's time at 148k vertices.
  std::unique_ptr<BoxTree> moving, recent;
  size_t built = 0;
  std::vector<int> moved;
  std::vector<char> moved_mark;   // whether it moved since the start (then in `moving` or `recent`, not `still`)
  std::vector<int> stamp;
  int query = 0;
  Impl(const Triangles& f, std::vector<Box> b)
      : faces(f), boxes(std::move(b)), still(boxes), moved_mark(f.rows(), 0), stamp(f.rows(), -1) {}
};

MovingTriangles::MovingTriangles(const Triangles& faces, const Points& positions) {
  check_faces(faces, positions);
  impl_ = std::make_unique<Impl>(faces, triangle_boxes(faces, positions));
}
MovingTriangles::~MovingTriangles() = default;

void MovingTriangles::move(const Points& positions, const std::vector<int>& changed) {
  Impl& m = *impl_;
  for (int f : changed) {
    m.boxes[f] = Box();
    for (int k = 0; k < 3; ++k) m.boxes[f].grow(positions.row(m.faces(f, k)).transpose());
    if (!m.moved_mark[f]) m.moved_mark[f] = 1, m.moved.push_back(f);
  }
  if (changed.empty()) return;
  auto boxes_of = [&](size_t from, size_t to) {
    std::vector<Box> out;
    out.reserve(to - from);
    for (size_t i = from; i < to; ++i) out.push_back(m.boxes[m.moved[i]]);
    return out;
  };
  if (m.moved.size() - m.built > m.built / 4) {  // many new ones: all in one tree again
    m.built = m.moved.size();
    m.moving = std::make_unique<BoxTree>(boxes_of(0, m.built));
    m.recent.reset();
    return;
  }
  m.moving->refit(boxes_of(0, m.built));
  m.recent = m.moved.size() > m.built ? std::make_unique<BoxTree>(boxes_of(m.built, m.moved.size())) : nullptr;
}

std::vector<std::pair<int, int>> MovingTriangles::pairs_involving(const Points& positions,
                                                                  const std::vector<int>& changed) {
  Impl& m = *impl_;
  ++m.query;
  for (int f : changed) m.stamp[f] = m.query;  // a pair within `changed` is tested once, from its smaller id
  std::vector<std::pair<int, int>> out;
  for (int f : changed) {
    auto test = [&](int g) {
      if (g == f || (m.stamp[g] == m.query && g < f)) return;
      if (crossing(m.faces, positions, f, g)) out.emplace_back(std::min(f, g), std::max(f, g));
    };
    // A moved triangle's box in `still` is stale: it is found in `moving` instead.
    m.still.overlapping(m.boxes[f], [&](int g) { if (!m.moved_mark[g]) test(g); });
    if (m.moving) m.moving->overlapping(m.boxes[f], [&](int i) { test(m.moved[i]); });
    if (m.recent) m.recent->overlapping(m.boxes[f], [&](int i) { test(m.moved[m.built + i]); });
  }
  std::sort(out.begin(), out.end());
  return out;
}

VertexFaces::VertexFaces(const Triangles& faces, int n_vertices)
    : start(n_vertices + 1, 0), face(3 * static_cast<size_t>(faces.rows())) {
  const int nf = static_cast<int>(faces.rows());
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) ++start[faces(f, c) + 1];
  for (int v = 0; v < n_vertices; ++v) start[v + 1] += start[v];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) face[fill[faces(f, c)]++] = f;
}

OwnCrossings::OwnCrossings(const Triangles& faces, std::vector<std::pair<int, int>> own, int rings)
    : own_(std::move(own)) {
  if (own_.empty()) return;
  const int nf = static_cast<int>(faces.rows());
  const VertexFaces around(faces, faces.size() ? faces.maxCoeff() + 1 : 0);
  std::vector<std::pair<int, int>> entries;  // (triangle, 2k + side)
  std::vector<int> stamp(nf, -1), grown;
  for (size_t k = 0; k < own_.size(); ++k)
    for (int side = 0; side < 2; ++side) {
      const int label = 2 * static_cast<int>(k) + side;
      grown.assign(1, side ? own_[k].second : own_[k].first);
      stamp[grown[0]] = label;
      for (int r = 0, begin = 0; r < rings; ++r) {
        const int end = static_cast<int>(grown.size());
        for (int i = begin; i < end; ++i)
          for (int c = 0; c < 3; ++c) {
            const int v = faces(grown[i], c);
            for (int j = around.start[v]; j < around.start[v + 1]; ++j)
              if (stamp[around.face[j]] != label) stamp[around.face[j]] = label, grown.push_back(around.face[j]);
          }
        begin = end;
      }
      for (int t : grown) entries.emplace_back(t, label);
    }
  std::sort(entries.begin(), entries.end());
  start_.assign(nf + 1, 0);
  near_.resize(entries.size());
  for (size_t i = 0; i < entries.size(); ++i) ++start_[entries[i].first + 1], near_[i] = entries[i].second;
  for (int f = 0; f < nf; ++f) start_[f + 1] += start_[f];
}

bool OwnCrossings::allows(const std::pair<int, int>& pair) const {
  if (start_.empty()) return false;
  const int n = static_cast<int>(start_.size()) - 1;
  if (pair.first < 0 || pair.second < 0 || pair.first >= n || pair.second >= n) return false;
  const auto b = near_.begin();
  const auto i0 = b + start_[pair.first], i1 = b + start_[pair.first + 1];
  const auto j0 = b + start_[pair.second], j1 = b + start_[pair.second + 1];
  // One side of a pair near the first triangle, the other side of the same pair near the second.
  for (auto it = i0; it != i1; ++it)
    if (std::binary_search(j0, j1, *it ^ 1)) return true;
  return false;
}

}  // namespace mimic
