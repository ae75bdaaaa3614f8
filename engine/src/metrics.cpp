#include "mimic/metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "mimic/align.hpp"
#include "mimic/error.hpp"

namespace mimic {

// ---- ground-truth error ------------------------------------------------------------------

namespace {

void check_ids(const std::vector<int>& ids, long rows) {
  for (int v : ids)
    if (v < 0 || v >= rows)
      throw std::invalid_argument("vertex id " + std::to_string(v) + " out of range (" + std::to_string(rows) +
                                  " vertices)");
}

void check_same_rows(const Points& R, const Points& G) {
  if (R.rows() != G.rows())
    throw std::invalid_argument("position sets differ in size: " + std::to_string(R.rows()) + " and " +
                                std::to_string(G.rows()) + " vertices");
}

}  // namespace

ErrorStats error_stats(const Points& R, const Points& G, const std::vector<int>* subset) {
  check_same_rows(R, G);
  std::vector<double> d;
  if (subset) {
    check_ids(*subset, R.rows());
    d.reserve(subset->size());
    for (int v : *subset) d.push_back((R.row(v) - G.row(v)).norm());
  } else {
    const Eigen::VectorXd all = (R - G).rowwise().norm();
    d.assign(all.data(), all.data() + all.size());
  }
  ErrorStats s;
  s.count = static_cast<int>(d.size());
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  double sum = 0.0, sum2 = 0.0;
  for (double x : d) sum += x, sum2 += x * x;
  const double n = static_cast<double>(d.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  s.max = d.back();
  const double h = 0.95 * (n - 1.0);
  const size_t lo = static_cast<size_t>(h);
  const size_t hi = std::min(lo + 1, d.size() - 1);
  s.p95 = d[lo] + (h - static_cast<double>(lo)) * (d[hi] - d[lo]);
  return s;
}

Points aligned(const Points& R, const Points& G, const std::vector<int>* fit, Motion motion) {
  check_same_rows(R, G);
  Eigen::VectorXd w;
  if (fit) {
    check_ids(*fit, R.rows());
    if (fit->empty()) return R;  // nothing to fit on
    // Weights select the fitted vertices without copying rows; a repeated id weighs more.
    w = Eigen::VectorXd::Zero(R.rows());
    for (int v : *fit) w[v] += 1.0;
  } else if (R.rows() == 0) {
    return R;
  }
  const Similarity T = umeyama(R, G, motion == Motion::similarity, fit ? &w : nullptr);
  Points moved = R * T.rotation.transpose();
  if (T.scale != 1.0) moved *= T.scale;
  return moved.rowwise() + T.translation.transpose();
}

ErrorStats aligned_error_stats(const Points& R, const Points& G, const std::vector<int>* subset, Motion motion) {
  return error_stats(aligned(R, G, subset, motion), G, subset);
}

std::vector<int> moving_vertices(const Points& F, const Points& G, double threshold) {
  check_same_rows(F, G);
  std::vector<int> ids;
  for (int i = 0; i < static_cast<int>(F.rows()); ++i)
    if ((G.row(i) - F.row(i)).norm() > threshold) ids.push_back(i);
  return ids;
}

// ---- surface health: flips ---------------------------------------------------------------

namespace {

void check_faces(const Triangles& faces, const Points& positions) {
  if (faces.size() && (faces.minCoeff() < 0 || faces.maxCoeff() >= positions.rows()))
    throw std::invalid_argument("triangle vertex ids out of range (" + std::to_string(positions.rows()) +
                                " vertices)");
}

std::array<Vec3, 3> corners(const Triangles& faces, const Points& p, int f) {
  return {p.row(faces(f, 0)).transpose(), p.row(faces(f, 1)).transpose(), p.row(faces(f, 2)).transpose()};
}

// The normal scaled by twice the area; none when the triangle has collapsed (height at most
// `ratio` times its longest edge: |n| = longest edge * height).
std::optional<Vec3> area_normal(const std::array<Vec3, 3>& t, double ratio) {
  const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double longest2 =
      std::max({(t[1] - t[0]).squaredNorm(), (t[2] - t[1]).squaredNorm(), (t[0] - t[2]).squaredNorm()});
  if (n.norm() <= ratio * longest2) return std::nullopt;
  return n;
}

}  // namespace

std::vector<int> flipped_triangles(const Triangles& faces, const Points& F, const Points& R,
                                   const FlipOptions& options) {
  check_same_rows(F, R);
  check_faces(faces, F);
  std::vector<int> ids;
  for (int f = 0; f < static_cast<int>(faces.rows()); ++f) {
    const auto nf = area_normal(corners(faces, F, f), options.collapse_ratio);
    if (!nf) continue;
    const auto nr = area_normal(corners(faces, R, f), options.collapse_ratio);
    if (!nr || nf->dot(*nr) < 0) ids.push_back(f);
  }
  return ids;
}

// ---- surface health: exact triangle-triangle intersection ----------------------------------
//
// Every decision below is the sign of an orientation determinant. Each is first evaluated in
// floating point with Shewchuk's a-priori error bound (Adaptive Precision Floating-Point
// Arithmetic and Fast Robust Geometric Predicates, 1997); only when the bound cannot vouch for
// the sign (near-degenerate or exactly degenerate input, e.g. coplanar triangles) is it
// recomputed exactly with expansion arithmetic from the same paper.

namespace {

// A real number as an unevaluated sum of doubles, nonoverlapping and by increasing magnitude,
// zeros removed: sums and products are exact (barring overflow and underflow), and the sign is
// that of the largest component.
class Exact {
 public:
  Exact(double x = 0.0) {  // NOLINT: implicit, so formulas read as with double
    if (x != 0.0) c_.push_back(x);
  }
  friend Exact operator+(Exact a, const Exact& b) {
    for (double x : b.c_) a.grow(x);
    return a;
  }
  friend Exact operator-(Exact a, const Exact& b) {
    for (double x : b.c_) a.grow(-x);
    return a;
  }
  friend Exact operator*(const Exact& a, const Exact& b) {
    Exact r;
    for (double x : a.c_)
      for (double y : b.c_) {
        const double p = x * y;
        r.grow(std::fma(x, y, -p));  // the rounding error of p, exactly
        r.grow(p);
      }
    return r;
  }
  int sign() const { return c_.empty() ? 0 : (c_.back() > 0 ? 1 : -1); }

 private:
  // Shewchuk's GROW-EXPANSION with zero elimination, in place: component i is written at or
  // before position i, after it was read.
  void grow(double b) {
    size_t out = 0;
    double q = b;
    for (double e : c_) {
      const double s = q + e, bv = s - q, err = (q - (s - bv)) + (e - bv);
      q = s;
      if (err != 0.0) c_[out++] = err;
    }
    c_.resize(out);
    if (q != 0.0) c_.push_back(q);
  }
  std::vector<double> c_;
};

constexpr double kEps = 0x1p-53;  // half an ulp of 1: the unit roundoff of double
constexpr double kOrient3dBound = (7.0 + 56.0 * kEps) * kEps;
constexpr double kOrient2dBound = (3.0 + 16.0 * kEps) * kEps;

int sign_of(double x) { return (x > 0) - (x < 0); }

// The expression of orient3d below, term for term, without rounding.
int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  auto diff = [](double x, double y) { return Exact(x) - Exact(y); };
  const Exact adx = diff(a.x(), d.x()), ady = diff(a.y(), d.y()), adz = diff(a.z(), d.z());
  const Exact bdx = diff(b.x(), d.x()), bdy = diff(b.y(), d.y()), bdz = diff(b.z(), d.z());
  const Exact cdx = diff(c.x(), d.x()), cdy = diff(c.y(), d.y()), cdz = diff(c.z(), d.z());
  return (adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy) + cdz * (adx * bdy - bdx * ady)).sign();
}

// Sign of det[a - d; b - d; c - d]: which side of the plane (a, b, c) d lies on, 0 on it.
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y(), adz = a.z() - d.z();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y(), bdz = b.z() - d.z();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y(), cdz = c.z() - d.z();
  const double bc = bdx * cdy, cb = cdx * bdy, ca = cdx * ady, ac = adx * cdy, ab = adx * bdy, ba = bdx * ady;
  const double det = adz * (bc - cb) + bdz * (ca - ac) + cdz * (ab - ba);
  const double permanent = (std::abs(bc) + std::abs(cb)) * std::abs(adz) +
                           (std::abs(ca) + std::abs(ac)) * std::abs(bdz) +
                           (std::abs(ab) + std::abs(ba)) * std::abs(cdz);
  // Every product zero (exactly so, rounding keeps nonzero products nonzero): so is det. This is
  // the common degenerate case, coplanar triangles in a coordinate plane.
  if (permanent == 0.0) return 0;
  if (std::abs(det) > kOrient3dBound * permanent) return sign_of(det);
  return orient3d_exact(a, b, c, d);
}

using P2 = std::array<double, 2>;

// Sign of det[a - c; b - c]: whether (a, b, c) turn counterclockwise, 0 if collinear.
int orient2d(const P2& a, const P2& b, const P2& c) {
  const double left = (a[0] - c[0]) * (b[1] - c[1]), right = (a[1] - c[1]) * (b[0] - c[0]);
  const double det = left - right;
  // A zero or sign-disagreeing product leaves no cancellation: the rounded sign is exact.
  if (left == 0.0 || right == 0.0 || (left > 0) != (right > 0)) return sign_of(det);
  if (std::abs(det) >= kOrient2dBound * std::abs(left + right)) return sign_of(det);
  const Exact e = (Exact(a[0]) - Exact(c[0])) * (Exact(b[1]) - Exact(c[1])) -
                  (Exact(a[1]) - Exact(c[1])) * (Exact(b[0]) - Exact(c[0]));
  return e.sign();
}

// Dropping coordinate k maps a plane one-to-one onto the other two unless the plane contains
// the k axis direction; for every plane some k works. So coplanar closed sets meet in space iff
// their three projections all meet, which spares computing the plane.
P2 drop(const Vec3& v, int k) { return {v[(k + 1) % 3], v[(k + 2) % 3]}; }

template <class MeetIn2d>
bool meet_in_all_projections(MeetIn2d&& meet) {
  return meet(0) && meet(1) && meet(2);
}

// p within the bounding box of segment (a, b); with p collinear with it, on the segment.
bool in_box(const P2& p, const P2& a, const P2& b) {
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= p[1] &&
         p[1] <= std::max(a[1], b[1]);
}

// Closed segments, either possibly a point.
bool segments_meet_2d(const P2& a, const P2& b, const P2& c, const P2& d) {
  const int o1 = orient2d(a, b, c), o2 = orient2d(a, b, d), o3 = orient2d(c, d, a), o4 = orient2d(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && in_box(c, a, b)) || (o2 == 0 && in_box(d, a, b)) || (o3 == 0 && in_box(a, c, d)) ||
         (o4 == 0 && in_box(b, c, d));
}

// Closed segment against a closed triangle, either possibly degenerate. If they meet, the
// segment crosses an edge or lies inside, endpoint a with it.
bool segment_meets_triangle_2d(const P2& a, const P2& b, const P2& p, const P2& q, const P2& r) {
  if (segments_meet_2d(a, b, p, q) || segments_meet_2d(a, b, q, r) || segments_meet_2d(a, b, r, p)) return true;
  if (orient2d(p, q, r) == 0) return false;  // a segment itself: its edges said it all
  const int s1 = orient2d(p, q, a), s2 = orient2d(q, r, a), s3 = orient2d(r, p, a);
  return !((s1 < 0 || s2 < 0 || s3 < 0) && (s1 > 0 || s2 > 0 || s3 > 0));
}

bool segments_meet(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  if (orient3d(a, b, c, d) != 0) return false;
  return meet_in_all_projections(
      [&](int k) { return segments_meet_2d(drop(a, k), drop(b, k), drop(c, k), drop(d, k)); });
}

// Collinear (or coincident) points: (q - p) x (r - p) = 0, whose components are the
// orientations of the three projections.
bool collinear(const Vec3& p, const Vec3& q, const Vec3& r) {
  return meet_in_all_projections([&](int k) { return orient2d(drop(p, k), drop(q, k), drop(r, k)) == 0; });
}

// Closed segment (a, b) against the closed triangle t; sa and sb are orient3d(t, a) and
// orient3d(t, b).
bool segment_meets_triangle(const Vec3& a, const Vec3& b, const std::array<Vec3, 3>& t, int sa, int sb) {
  if (sa * sb > 0) return false;  // both strictly on one side
  if (sa != 0 || sb != 0) {
    // The segment meets t's plane in one point X; it is in t iff X is on the inner side of (or
    // on) all three edges. orient3d(a, b, edge) has the sign of X's 2D orientation against the
    // edge, times one common factor, so the test needs no X.
    const int s1 = orient3d(a, b, t[0], t[1]), s2 = orient3d(a, b, t[1], t[2]), s3 = orient3d(a, b, t[2], t[0]);
    return !((s1 < 0 || s2 < 0 || s3 < 0) && (s1 > 0 || s2 > 0 || s3 > 0));
  }
  // sa = sb = 0: coplanar, or t has no plane (a segment or a point, the union of its edges).
  if (collinear(t[0], t[1], t[2]))
    return segments_meet(a, b, t[0], t[1]) || segments_meet(a, b, t[1], t[2]) || segments_meet(a, b, t[2], t[0]);
  return meet_in_all_projections([&](int k) {
    return segment_meets_triangle_2d(drop(a, k), drop(b, k), drop(t[0], k), drop(t[1], k), drop(t[2], k));
  });
}

bool triangles_meet(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t) {
  std::array<int, 3> st, ts;  // orientation of s's corners against t's plane, and vice versa
  for (int i = 0; i < 3; ++i) st[i] = orient3d(t[0], t[1], t[2], s[i]);
  if (st[0] * st[1] > 0 && st[1] * st[2] > 0) return false;
  for (int i = 0; i < 3; ++i) ts[i] = orient3d(s[0], s[1], s[2], t[i]);
  if (ts[0] * ts[1] > 0 && ts[1] * ts[2] > 0) return false;
  // Closed convex sets: an extreme point of their intersection lies on the boundary of one of
  // them, so they meet iff an edge of one meets the other.
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (segment_meets_triangle(s[i], s[j], t, st[i], st[j]) || segment_meets_triangle(t[i], t[j], s, ts[i], ts[j]))
      return true;
  }
  return false;
}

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

}  // namespace

bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                         const Vec3& b2) {
  return triangles_meet({a0, a1, a2}, {b0, b1, b2});
}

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

// ---- inputs ------------------------------------------------------------------------------

namespace {

std::string face_text(const Triangles& f, int i) {
  return "(" + std::to_string(f(i, 0)) + " " + std::to_string(f(i, 1)) + " " + std::to_string(f(i, 2)) + ")";
}

bool same_cycle(const Triangles& a, const Triangles& b, int i) {
  for (int r = 0; r < 3; ++r)
    if (a(i, 0) == b(i, r) && a(i, 1) == b(i, (r + 1) % 3) && a(i, 2) == b(i, (r + 2) % 3)) return true;
  return false;
}

}  // namespace

void check_same_topology(const Mesh& a, const std::string& a_name, const Mesh& b, const std::string& b_name) {
  const std::string why = " (the meshes must share topology)";
  if (a.n_vertices() != b.n_vertices())
    input_error(b_name, std::to_string(b.n_vertices()) + " vertices, but " + a_name + " has " +
                            std::to_string(a.n_vertices()) + why);
  if (a.n_faces() != b.n_faces())
    input_error(b_name, std::to_string(b.n_faces()) + " triangles, but " + a_name + " has " +
                            std::to_string(a.n_faces()) + why);
  const Triangles fa = a.faces(), fb = b.faces();
  for (int i = 0; i < static_cast<int>(fa.rows()); ++i)
    if (!same_cycle(fa, fb, i))
      input_error(b_name, "triangle " + std::to_string(i) + " is " + face_text(fb, i) + ", but " + face_text(fa, i) +
                              " in " + a_name + why);
}

}  // namespace mimic
