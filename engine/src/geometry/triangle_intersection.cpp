// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This file: the exact triangle-triangle intersection test.
#include <array>
#include <cmath>
#include <vector>

#include "mimic/geometry/crossings.hpp"
#include "geometry/crossings_detail.hpp"

namespace mimic {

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
}  // namespace

namespace geometry_detail {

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

}  // namespace geometry_detail

bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                         const Vec3& b2) {
  return geometry_detail::triangles_meet({a0, a1, a2}, {b0, b1, b2});
}

}  // namespace mimic
