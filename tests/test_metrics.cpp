// Evaluation metrics: ground-truth error, moving vertices, flips, self-intersections, topology.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <doctest/doctest.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "helpers.hpp"
#include "mimic/core/error.hpp"
#include "mimic/eval/evaluation.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/eval/metrics.hpp"
#include "mimic/geometry/crossings.hpp"

using namespace mimic;

namespace {

using test::contains;
using test::input_error_of;

// A grid of spacing 0.01 lifted into a bump (a height field: it cannot cross itself), so that
// nothing relies on flat geometry.
Points bumpy_grid_positions(const Mesh& grid) {
  Points p = grid.positions();
  for (int i = 0; i < p.rows(); ++i) p(i, 2) = 0.02 * std::sin(30 * p(i, 0)) * std::cos(20 * p(i, 1));
  return p;
}

Points rows(std::initializer_list<Vec3> vs) {
  Points p(static_cast<long>(vs.size()), 3);
  long i = 0;
  for (const Vec3& v : vs) p.row(i++) = v.transpose();
  return p;
}

Triangles tri_rows(std::initializer_list<std::array<int, 3>> fs) {
  Triangles t(static_cast<long>(fs.size()), 3);
  long i = 0;
  for (const auto& f : fs) t.row(i++) << f[0], f[1], f[2];
  return t;
}

Mesh mesh_of(const Points& p, const Triangles& f) {
  TriMesh m;
  std::vector<TriMesh::VertexHandle> v;
  for (long i = 0; i < p.rows(); ++i) v.push_back(m.add_vertex(TriMesh::Point(p(i, 0), p(i, 1), p(i, 2))));
  for (long i = 0; i < f.rows(); ++i) m.add_face(v[f(i, 0)], v[f(i, 1)], v[f(i, 2)]);
  return Mesh(std::move(m));
}

// Both orders of the two triangles and a cyclic shift of each must agree.
bool meet_any_order(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t) {
  const bool r = triangles_intersect(s[0], s[1], s[2], t[0], t[1], t[2]);
  CHECK(triangles_intersect(t[0], t[1], t[2], s[0], s[1], s[2]) == r);
  CHECK(triangles_intersect(s[1], s[2], s[0], t[2], t[0], t[1]) == r);
  CHECK(triangles_intersect(s[0], s[2], s[1], t[0], t[2], t[1]) == r);  // orientation is irrelevant
  return r;
}

// An independent test for triangles in general position (Möller 1997): the intervals the two
// triangles cut from the line where their planes meet overlap.
bool moller_meet(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t) {
  auto interval = [](const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& plane, const Vec3& dir, double& lo,
                     double& hi) {
    const Vec3 n = (plane[1] - plane[0]).cross(plane[2] - plane[0]);
    double d[3];
    for (int i = 0; i < 3; ++i) d[i] = n.dot(a[i] - plane[0]);
    if ((d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0)) return false;
    // The vertex alone on its side of the plane, and where its two edges cross the plane.
    int k = (d[0] * d[1] > 0) ? 2 : (d[0] * d[2] > 0) ? 1 : 0;
    double ts[2];
    for (int e = 0, m = 0; e < 3; ++e)
      if (e != k) {
        const Vec3 x = a[k] + (a[e] - a[k]) * (d[k] / (d[k] - d[e]));
        ts[m++] = dir.dot(x);
      }
    lo = std::min(ts[0], ts[1]), hi = std::max(ts[0], ts[1]);
    return true;
  };
  const Vec3 dir = (s[1] - s[0]).cross(s[2] - s[0]).cross((t[1] - t[0]).cross(t[2] - t[0]));
  double a0, a1, b0, b1;
  if (!interval(s, t, dir, a0, a1) || !interval(t, s, dir, b0, b1)) return false;
  return a0 <= b1 && b0 <= a1;
}

std::vector<std::pair<int, int>> brute_force_pairs(const Triangles& f, const Points& p) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < f.rows(); ++i)
    for (int j = i + 1; j < f.rows(); ++j) {
      bool shared = false;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) shared |= f(i, a) == f(j, b);
      if (!shared && triangles_intersect(p.row(f(i, 0)).transpose(), p.row(f(i, 1)).transpose(),
                                         p.row(f(i, 2)).transpose(), p.row(f(j, 0)).transpose(),
                                         p.row(f(j, 1)).transpose(), p.row(f(j, 2)).transpose()))
        out.emplace_back(i, j);
    }
  return out;
}

// A strip bent along a figure-eight (sin t, sin t cos t), t from -0.5 over `turn` radians along
// the grid's x: past t = pi (turn > pi + 0.5) the sheet passes through itself across its width.
Points folded_strip(const Mesh& g, double turn) {
  const Points x = g.positions();
  const double x_max = x.col(0).maxCoeff();
  Points p(x.rows(), 3);
  for (int i = 0; i < p.rows(); ++i) {
    const double t = -0.5 + turn * x(i, 0) / x_max;
    p.row(i) << std::sin(t), 0.1 * x(i, 1), std::sin(t) * std::cos(t);
  }
  return p;
}

// 300 triangles over a pool of 80 vertices on a coarse lattice (quarters of a unit cube):
// exact contacts, coplanar pairs and shared vertices are common.
struct Soup {
  Points p{80, 3};
  Triangles f{300, 3};
};
Soup lattice_soup(std::mt19937& rng) {
  std::uniform_int_distribution<int> q(0, 4), id(0, 79);
  Soup s;
  for (int i = 0; i < 80; ++i) s.p.row(i) << 0.25 * q(rng), 0.25 * q(rng), 0.25 * q(rng);
  for (int i = 0; i < 300; ++i) {
    do {
      s.f.row(i) << id(rng), id(rng), id(rng);
    } while (s.f(i, 0) == s.f(i, 1) || s.f(i, 1) == s.f(i, 2) || s.f(i, 0) == s.f(i, 2));
  }
  return s;
}

// The pairs of `all` with a triangle in `subset` (ids below nf).
std::vector<std::pair<int, int>> pairs_touching(const std::vector<std::pair<int, int>>& all,
                                                const std::vector<int>& subset, int nf) {
  std::vector<char> in(nf, 0);
  for (int t : subset) in[t] = 1;
  std::vector<std::pair<int, int>> out;
  for (const auto& pr : all)
    if (in[pr.first] || in[pr.second]) out.push_back(pr);
  return out;
}

}  // namespace

TEST_CASE("metrics: identical meshes have zero error, no flips and no self-intersections") {
  const Mesh g = test::grid(8, 6, 0.01);
  const Points p = bumpy_grid_positions(g);
  const std::vector<int> some{0, 5, 17};
  for (const std::vector<int>* subset : {static_cast<const std::vector<int>*>(nullptr), &some}) {
    const ErrorStats raw = error_stats(p, p, subset), rigid = rigid_error_stats(p, p, subset);
    CHECK(raw.count == (subset ? 3 : 48));
    CHECK(raw.mean == 0.0);
    CHECK(raw.p95 == 0.0);
    CHECK(raw.max == 0.0);
    CHECK(raw.rms == 0.0);
    CHECK(rigid.count == raw.count);
    CHECK(rigid.max < 1e-14);
  }
  CHECK(moving_vertices(p, p, 0.001).empty());
  CHECK(count_flipped_triangles(g.faces(), p, p) == 0);
  CHECK(count_self_intersections(g.faces(), p) == 0);
  CHECK_NOTHROW(check_same_topology(g, "F.obj", g, "R.obj"));
}

TEST_CASE("metrics: a known per-vertex offset gives the known mean, p95, max and rms") {
  // Vertex i of a flat 5 x 4 grid moves i mm along z: d_i = i mm, i = 0..19.
  const Mesh g = test::grid(5, 4, 0.01);
  const Points F = g.positions();
  Points R = F;
  for (int i = 0; i < 20; ++i) R(i, 2) = 0.001 * i;
  const ErrorStats s = error_stats(R, F);
  CHECK(s.count == 20);
  CHECK(s.mean == doctest::Approx(0.0095).epsilon(1e-12));
  CHECK(s.max == doctest::Approx(0.019).epsilon(1e-12));
  CHECK(s.p95 == doctest::Approx(0.01805).epsilon(1e-12));  // 0.95 * 19 = 18.05: between 18 and 19 mm
  CHECK(s.rms == doctest::Approx(std::sqrt(0.001 * 0.001 * 2470.0 / 20.0)).epsilon(1e-12));  // sum i^2 = 2470

  const std::vector<int> two{3, 1};
  const ErrorStats t = error_stats(R, F, &two);
  CHECK(t.count == 2);
  CHECK(t.mean == doctest::Approx(0.002));
  CHECK(t.max == doctest::Approx(0.003));
  CHECK(t.p95 == doctest::Approx(0.001 + 0.95 * 0.002));

  const std::vector<int> none;
  const ErrorStats e = error_stats(R, F, &none);
  CHECK(e.count == 0);
  CHECK(e.max == 0.0);

  // A pure translation is all pose: the rigid fit removes it.
  const ErrorStats r = rigid_error_stats(R, F);
  CHECK(r.rms <= s.rms);
  CHECK(rigid_error_stats(F.rowwise() + Eigen::RowVector3d(0, 0, 0.004), F).max < 1e-12);

  const std::vector<int> bad{20};
  CHECK_THROWS_AS(error_stats(R, F, &bad), std::invalid_argument);
  CHECK_THROWS_AS(error_stats(R.topRows(10), F), std::invalid_argument);
}

TEST_CASE("metrics: a rigidly moved mesh has large raw error and no rigid-aligned error") {
  const Mesh g = test::grid(10, 10, 0.01);
  const Points G = bumpy_grid_positions(g);
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Points R = (G * rot.transpose()).rowwise() + Eigen::RowVector3d(0.05, -0.02, 0.1);

  const ErrorStats raw = error_stats(R, G), rigid = rigid_error_stats(R, G);
  CHECK(raw.mean > 0.05);
  CHECK(rigid.max < 1e-12);
  CHECK((rigidly_aligned(R, G) - G).cwiseAbs().maxCoeff() < 1e-12);

  // Fitted on a few vertices only, the motion is still the whole mesh's.
  const std::vector<int> few{0, 9, 45, 90, 99};
  CHECK(rigid_error_stats(R, G, &few).max < 1e-12);
  CHECK((rigidly_aligned(R, G, &few) - G).cwiseAbs().maxCoeff() < 1e-12);

  // A local dent survives the alignment; the pose offset does not.
  Points dented = R;
  dented.row(55) += 0.003 * Eigen::RowVector3d(0, 0, 1);
  const ErrorStats d = rigid_error_stats(dented, G);
  CHECK(d.max == doctest::Approx(0.003).epsilon(0.05));
  CHECK(d.rms <= error_stats(dented, G).rms);
}

TEST_CASE("metrics: the shape error forgives pose and size: a moved, scaled copy scores zero, a bump its own mean") {
  // A 21 x 21 grid of spacing 1 cm, symmetric about its centre vertex (220).
  const Mesh g = test::grid(21, 21, 0.01);
  const Points flat = g.positions();
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  // Points, not auto: an Eigen expression would outlive the temporaries it refers to.
  auto moved = [&](const Points& p) -> Points { return ((1.3 * p) * rot.transpose()).rowwise() + Eigen::RowVector3d(0.2, -0.1, 0.4); };

  // A copy rotated, moved and scaled by 1.3: all pose and size, no shape.
  const Points G = bumpy_grid_positions(g);
  const ErrorStats copy = shape_error_stats(moved(G), G);
  CHECK(copy.count == 441);
  CHECK(copy.max < 1e-12);
  CHECK(rigid_error_stats(moved(G), G).mean > 0.01);  // the rigid fit cannot forgive the size
  const std::vector<int> some{0, 20, 220, 400, 440, 7};
  CHECK(shape_error_stats(moved(G), G, &some).max < 1e-12);

  // The truth has a bump of height 3 mm and radius 5 cm at the centre: b = h (1 - r^2/w^2)^2.
  // Mirror symmetric about the centre in x and in y, it gives the best similarity nothing to
  // turn, and along z, normal to the plane, nothing to scale: the translation takes its mean,
  // so the shape error of vertex i is |b_i - mean b|.
  const double h = 0.003, w = 0.05;
  Points bumped = flat;
  Eigen::VectorXd b(flat.rows());
  std::vector<int> outside;
  for (int i = 0; i < flat.rows(); ++i) {
    const double r2 = (flat.row(i) - flat.row(220)).squaredNorm();
    b[i] = r2 < w * w ? h * std::pow(1 - r2 / (w * w), 2) : 0.0;
    bumped(i, 2) += b[i];
    if (b[i] == 0.0) outside.push_back(i);
  }
  const double want = (b.array() - b.mean()).abs().mean();
  const ErrorStats bump = shape_error_stats(moved(flat), bumped);
  CHECK(want > 1e-4);
  CHECK(bump.mean == doctest::Approx(want).epsilon(1e-9));
  CHECK(bump.max == doctest::Approx(h - b.mean()).epsilon(1e-9));
  // Over the vertices off the bump, aligned on them alone, the shape is exact.
  CHECK(shape_error_stats(moved(flat), bumped, &outside).max < 1e-12);
}

TEST_CASE("metrics: the face subset is the ICT narrow face on an ICT mesh, what --face-vertices says, or none") {
  CHECK(face_subset(-1, kIctVertices, "--face-vertices").size() == 6706);
  CHECK(face_subset(-1, kIctVertices, "--face-vertices").back() == 6705);
  CHECK(face_subset(-1, 441, "--face-vertices").empty());  // another topology: no face figure unless asked
  CHECK(face_subset(0, kIctVertices, "--face-vertices").empty());
  CHECK(face_subset(40, 441, "--face-vertices").size() == 40);
  CHECK(contains(input_error_of([] { face_subset(500, 441, "--face-vertices"); }),
                 "--face-vertices 500: the mesh has 441 vertices"));
  // shape_error aligns the face on itself: a bump outside it does not reach the face figure.
  const Mesh g = test::grid(21, 21, 0.01);
  const Points F = g.positions();
  Points G = F;
  G(440, 2) += 0.004;
  const ShapeError s = shape_error(F, G, face_subset(420, 441, "--face-vertices"));
  CHECK(s.face.count == 420);
  CHECK(s.face.max < 1e-12);
  CHECK(s.all.max > 0.003);
}

TEST_CASE("metrics: moving vertices are those moved more than the threshold") {
  const Mesh g = test::grid(2, 2, 1.0);
  const Points F = g.positions();  // the z = 0 plane: offsets along z are exact
  Points G = F;
  G(0, 2) = 0.0005;
  G(1, 2) = 0.001;  // exactly the threshold: does not move
  G(2, 2) = -0.002;
  G(3, 2) = 0.0011;
  CHECK(moving_vertices(F, G, 0.001) == std::vector<int>{2, 3});
  CHECK(moving_vertices(F, G, 0.0).size() == 4);
}

TEST_CASE("metrics: a vertex moved across its opposite edge flips its triangle") {
  // 3 x 3 grid; vertex 2 = (2, 0) belongs to triangle 2 = (1, 2, 5) only.
  const Mesh g = test::grid(3, 3, 1.0);
  const Triangles f = g.faces();
  REQUIRE(f.row(2) == Eigen::RowVector3i(1, 2, 5));
  const Points F = g.positions();

  Points R = F;
  R.row(2) = Eigen::RowVector3d(1.2, 0.9, 0.0);  // across the edge (1, 0)-(2, 1)
  CHECK(flipped_triangles(f, F, R) == std::vector<int>{2});

  R.row(2) = Eigen::RowVector3d(1.9, 0.2, 0.3);  // moved, tilted, not across
  CHECK(count_flipped_triangles(f, F, R) == 0);

  R.row(2) = Eigen::RowVector3d(1.5, 0.5, 0.0);  // onto the edge's midpoint: collapsed
  CHECK(flipped_triangles(f, F, R) == std::vector<int>{2});

  // Collapsed already in F: no orientation to lose, never counted.
  CHECK(count_flipped_triangles(f, R, F) == 0);

  // The whole mesh mirrored through the plane x = 1: every triangle turns over.
  Points M = F;
  M.col(0) = 2.0 - M.col(0).array();
  CHECK(count_flipped_triangles(f, F, M) == 8);
}

TEST_CASE("metrics: hand-made triangle pairs intersect exactly when they should") {
  using T = std::array<Vec3, 3>;
  const T a{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  auto shifted = [](const T& t, const Vec3& d) { return T{t[0] + d, t[1] + d, t[2] + d}; };

  // Piercing and missing.
  const T wall{Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1), Vec3(3, 0.5, 0)};
  CHECK(meet_any_order(a, wall));
  CHECK(!meet_any_order(a, shifted(wall, Vec3(5, 0, 0))));
  CHECK(!meet_any_order(a, shifted(wall, Vec3(0, 0, 1.0001))));
  CHECK(!meet_any_order(a, shifted(a, Vec3(0, 0, 1e-12))));  // parallel planes

  // Touching counts: a vertex on the face, on an edge, on a corner; an edge across an edge.
  CHECK(meet_any_order(a, T{Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, 1), Vec3(1, 0.7, 1)}));
  CHECK(meet_any_order(a, T{Vec3(1, 1, 0), Vec3(1, 1, 1), Vec3(2, 2, 1)}));
  CHECK(meet_any_order(a, T{Vec3(2, 0, 0), Vec3(3, 0, 1), Vec3(3, 1, 1)}));
  CHECK(meet_any_order(a, T{Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(1, 0, 1)}));  // edge through a's interior
  CHECK(!meet_any_order(a, T{Vec3(0.5, 0.5, 1e-15), Vec3(0.5, 0.5, 1), Vec3(1, 0.7, 1)}));

  // Coplanar: overlapping, nested, edge to edge, corner to corner, apart.
  CHECK(meet_any_order(a, shifted(a, Vec3(0.5, 0.5, 0))));
  CHECK(meet_any_order(a, T{Vec3(0.2, 0.2, 0), Vec3(0.5, 0.2, 0), Vec3(0.2, 0.5, 0)}));
  CHECK(meet_any_order(a, T{Vec3(1, 1, 0), Vec3(2, 2, 0), Vec3(0, 2, 0)}));
  CHECK(meet_any_order(a, T{Vec3(2, 0, 0), Vec3(3, 0, 0), Vec3(3, 1, 0)}));
  CHECK(!meet_any_order(a, T{Vec3(1.01, 1.01, 0), Vec3(2, 2, 0), Vec3(0.5, 2, 0)}));
  // Exactly coplanar in the tilted plane x + y + z = 1, where the rounded determinants cannot
  // vouch for a sign: overlapping, corner to corner, apart.
  const T slope{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  CHECK(meet_any_order(slope, shifted(slope, Vec3(0.25, -0.25, 0))));
  CHECK(meet_any_order(slope, shifted(slope, Vec3(1, -1, 0))));
  CHECK(!meet_any_order(slope, shifted(slope, Vec3(1.125, -1, -0.125))));

  // Degenerate triangles: a segment and a point, through, on and off the face.
  CHECK(meet_any_order(a, T{Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, 1)}));
  CHECK(!meet_any_order(a, T{Vec3(2, 2, -1), Vec3(2, 2, 0), Vec3(2, 2, 1)}));
  CHECK(meet_any_order(a, T{Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0.5, 0)}));
  CHECK(!meet_any_order(a, T{Vec3(0.5, 0.5, 0.1), Vec3(0.5, 0.5, 0.1), Vec3(0.5, 0.5, 0.1)}));
  CHECK(meet_any_order(a, T{Vec3(-1, 1, 0), Vec3(0, 1, 0), Vec3(3, 1, 0)}));  // a segment lying across the face
  // Two segments: crossing, and skew although all three of their axis projections cross.
  const T diagonal{Vec3(0, 0, 0), Vec3(0.5, 0.5, 0.5), Vec3(1, 1, 1)};
  CHECK(meet_any_order(diagonal, T{Vec3(1, 0, 0.25), Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0.75)}));
  CHECK(!meet_any_order(diagonal, T{Vec3(1, 0, 0.25), Vec3(0.5, 0.5, 0.625), Vec3(0, 1, 1)}));
}

TEST_CASE("metrics: the exact triangle test agrees with Moller's on random triangles") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_vec = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  int hits = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::array<Vec3, 3> s{random_vec(), random_vec(), random_vec()}, t{random_vec(), random_vec(), random_vec()};
    const bool exact = triangles_intersect(s[0], s[1], s[2], t[0], t[1], t[2]);
    CHECK(exact == moller_meet(s, t));
    hits += exact;
  }
  CHECK(hits > 1000);  // both outcomes well represented
  CHECK(hits < 19000);
}

TEST_CASE("metrics: coplanar and touching triangles with large coordinates are decided exactly") {
  // Integer points on the plane x + y + z = 2^29: exactly coplanar, but the products in the
  // orientation determinants exceed 53 bits, so rounded arithmetic alone misjudges them. The
  // plane projects one-to-one onto xy, where 128-bit integers give the exact answer: two
  // triangles are apart iff an edge line of one has the other strictly outside.
  using T = std::array<Vec3, 3>;
  auto orient = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    const __int128 d = static_cast<__int128>(q.x() - p.x()) * static_cast<__int128>(r.y() - p.y()) -
                       static_cast<__int128>(q.y() - p.y()) * static_cast<__int128>(r.x() - p.x());
    return (d > 0) - (d < 0);
  };
  auto separates = [&](const T& s, const T& t) {
    for (int i = 0; i < 3; ++i) {
      const Vec3 &p = s[i], &q = s[(i + 1) % 3];
      const int inside = orient(p, q, s[(i + 2) % 3]);
      if (orient(p, q, t[0]) * inside < 0 && orient(p, q, t[1]) * inside < 0 && orient(p, q, t[2]) * inside < 0)
        return true;
    }
    return false;
  };
  const double n = 0x1p29;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coord(0, 1 << 27), kind(0, 2);
  auto on_plane = [&](double x, double y) { return Vec3(x, y, n - x - y); };
  auto random_point = [&] { return on_plane(2.0 * coord(rng), 2.0 * coord(rng)); };  // even: midpoints exact
  int hits = 0, contacts = 0;
  for (int k = 0; k < 3000; ++k) {
    const T s{random_point(), random_point(), random_point()};
    T t{random_point(), random_point(), random_point()};
    const int how = kind(rng);
    if (how == 1) t[0] = s[0];                 // a shared corner position
    if (how == 2) t[0] = 0.5 * (s[1] + s[2]);  // a corner on an edge
    if (orient(s[0], s[1], s[2]) == 0 || orient(t[0], t[1], t[2]) == 0) continue;
    const bool want = !separates(s, t) && !separates(t, s);
    CAPTURE(k);
    CHECK(meet_any_order(s, t) == want);
    hits += want;
    contacts += want && how != 0;
  }
  CHECK(hits > 500);
  CHECK(contacts > 200);

  // A corner of t at the least lattice distance from an edge (p, q) of s, just outside or just
  // inside: det((a, b), r - p) = +-1 while its products are near 2^60. With a v - b u = 1
  // (extended Euclid), r = p +- (u, v) + m (a, b) with m bringing r between p and q.
  std::uniform_int_distribution<long long> big(1LL << 29, 1LL << 30);
  int outside = 0;
  for (int k = 0; k < 500; ++k) {
    const long long a = big(rng), b = big(rng);
    long long x = 1, y = 0, x1 = 0, y1 = 1, r0 = a, r1 = b;  // a x + b y = r0 throughout
    while (r1) {
      const long long qt = r0 / r1;
      r0 -= qt * r1, std::swap(r0, r1);
      x -= qt * x1, std::swap(x, x1);
      y -= qt * y1, std::swap(y, y1);
    }
    if (r0 != 1) continue;  // not coprime
    const int side = k % 2 ? 1 : -1;
    const long long u = -y * side, v = x * side;  // a v - b u = side
    const long double along = (static_cast<long double>(u) * a + static_cast<long double>(v) * b) /
                              (static_cast<long double>(a) * a + static_cast<long double>(b) * b);
    const long long m = -static_cast<long long>(std::floor(along));
    const double px = 2.0 * coord(rng), py = 2.0 * coord(rng);
    const Vec3 p = on_plane(px, py), q = on_plane(px + a, py + b), w = on_plane(px + a + b, py + b - a);
    const Vec3 r = on_plane(px + u + m * a, py + v + m * b);
    const Vec3 d = on_plane(-static_cast<double>(b), static_cast<double>(a)) - on_plane(0, 0);  // away from s
    const T s{p, q, w}, t{r, r + d, r + d + (q - p)};
    const bool want = !separates(s, t) && !separates(t, s);
    CAPTURE(k);
    CHECK(want == (side < 0));
    CHECK(meet_any_order(s, t) == want);
    outside += side > 0;
  }
  CHECK(outside > 100);
}

TEST_CASE("metrics: two separate triangles piercing each other count once") {
  const Points p = rows({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1),
                         Vec3(3, 0.5, 0)});
  const Triangles f = tri_rows({{0, 1, 2}, {3, 4, 5}});
  CHECK(count_self_intersections(f, p) == 1);
  CHECK(self_intersecting_pairs(f, p) == std::vector<std::pair<int, int>>{{0, 1}});
  Points apart = p;
  apart.bottomRows(3).col(0).array() += 5.0;
  CHECK(count_self_intersections(f, apart) == 0);
}

TEST_CASE("metrics: triangles sharing a vertex or an edge never count") {
  // Folded flat onto each other across their shared edge (0, 1): they overlap, yet are neighbours.
  const Points folded = rows({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(1, 1.5, 0)});
  CHECK(count_self_intersections(tri_rows({{0, 1, 2}, {1, 0, 3}}), folded) == 0);
  // Sharing vertex 0 only, the second cuts right through the first.
  const Points fan = rows({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(2, 2, 1), Vec3(2, 2, -1)});
  CHECK(count_self_intersections(tri_rows({{0, 1, 2}, {0, 3, 4}}), fan) == 0);
  // The same positions as separate vertices do count.
  const Points fan_split = rows({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 0), Vec3(2, 2, 1),
                                 Vec3(2, 2, -1)});
  CHECK(count_self_intersections(tri_rows({{0, 1, 2}, {3, 4, 5}}), fan_split) == 1);

  // A flat grid: every neighbour touches, nothing intersects.
  const Mesh g = test::grid(30, 20, 0.002);
  CHECK(count_self_intersections(g.faces(), g.positions()) == 0);
}

TEST_CASE("metrics: a grid folded through itself self-intersects") {
  // A strip bent along a figure-eight (sin t, sin t cos t): the sheet passes through itself at
  // t = 0 and t = pi, across its whole width.
  const Mesh g = test::grid(40, 5, 1.0);
  Points p = folded_strip(g, M_PI + 1.0);
  const int crossing = count_self_intersections(g.faces(), p);
  CHECK(crossing > 0);
  CHECK(crossing == static_cast<int>(brute_force_pairs(g.faces(), p).size()));

  // Cut short of t = pi, the strip no longer reaches itself.
  p = folded_strip(g, 3.0);
  CHECK(count_self_intersections(g.faces(), p) == 0);
}

TEST_CASE("metrics: where F crosses itself, the same two sheets may cross a little elsewhere, and nothing else may") {
  // F: a flat sheet (20 x 12, spacing 1) and a second one standing through it along y = 3, as
  // ICT's closed lips are pressed into each other. The standing sheet's vertex rows run along z.
  const Mesh flat = test::grid(20, 12, 1.0), standing = test::grid(20, 6, 1.0);
  const Triangles sf = flat.faces(), ss = standing.faces();
  const int nf = static_cast<int>(flat.n_vertices());
  Triangles faces(sf.rows() + ss.rows(), 3);
  faces << sf, (ss.array() + nf).matrix();
  const auto shape = [&](double y) {  // the standing sheet at y
    Points p(nf + standing.n_vertices(), 3);
    p.topRows(nf) = flat.positions();
    const Points q = standing.positions();
    for (int v = 0; v < q.rows(); ++v) p.row(nf + v) << q(v, 0) + 0.3, y, q(v, 1) - 2.6;
    return p;
  };
  const auto own_pairs = self_intersecting_pairs(faces, shape(3.2));
  REQUIRE(!own_pairs.empty());
  const OwnCrossings own(faces, own_pairs);
  for (const auto& pr : own_pairs) CHECK(own.allows(pr));
  const auto count_new = [&](const Points& p) {
    int n = 0, strict = 0;
    for (const auto& pr : self_intersecting_pairs(faces, p))
      n += !own.allows(pr), strict += !std::binary_search(own_pairs.begin(), own_pairs.end(), pr);
    return std::pair{n, strict};
  };
  // Moved by less than a triangle, the sheets cross in other pairs, next to F's own: allowed.
  const auto [near, near_strict] = count_new(shape(3.7));
  CHECK(near_strict > 0);
  CHECK(near == 0);
  // Moved 5 triangles on, they cross where F's sheets do not meet: new.
  const auto [far, far_strict] = count_new(shape(8.2));
  CHECK(far == far_strict);
  CHECK(far > 0);
  CHECK(OwnCrossings().allows({0, 1}) == false);
}

TEST_CASE("metrics: the hierarchy finds exactly the pairs brute force finds") {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SUBCASE("small separate triangles in general position") {
    Points p(900, 3);
    Triangles f(300, 3);
    for (int i = 0; i < 300; ++i) {
      const Vec3 c(u(rng), u(rng), u(rng));
      for (int k = 0; k < 3; ++k) {
        p.row(3 * i + k) = (c + 0.15 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).transpose();
        f(i, k) = 3 * i + k;
      }
    }
    const auto pairs = self_intersecting_pairs(f, p);
    CHECK(pairs.size() > 20);
    CHECK(pairs == brute_force_pairs(f, p));
  }
  SUBCASE("shared vertices on a coarse lattice: touching, coplanar and degenerate pairs") {
    const auto [p, f] = lattice_soup(rng);
    const auto pairs = self_intersecting_pairs(f, p);
    CHECK(pairs.size() > 100);
    CHECK(pairs == brute_force_pairs(f, p));
  }
}

TEST_CASE("metrics: the pairs involving a subset are the full search's pairs that touch it") {
  // The figure-eight strip of the test above, long enough (2,380 triangles) that a big
  // subset is searched in parallel and a small one serially.
  const Mesh g = test::grid(120, 11, 1.0);
  const Triangles f = g.faces();
  const Points p = folded_strip(g, M_PI + 1.0);
  const auto all = self_intersecting_pairs(f, p);
  REQUIRE(all.size() > 10);
  const int nf = static_cast<int>(f.rows());
  auto touching = [&](const std::vector<int>& subset) { return pairs_touching(all, subset, nf); };
  std::vector<int> every(nf);
  std::iota(every.begin(), every.end(), 0);
  CHECK(self_intersecting_pairs_involving(f, p, every) == all);
  CHECK(self_intersecting_pairs_involving(f, p, {}).empty());
  // One triangle of a crossing pair, alone: the pair is found from either side, with its other
  // crossings; both of its triangles, in reverse and repeated: each pair once.
  const auto [a, b] = all[all.size() / 2];
  CHECK(self_intersecting_pairs_involving(f, p, {a}) == touching({a}));
  CHECK(self_intersecting_pairs_involving(f, p, {b}) == touching({b}));
  CHECK(self_intersecting_pairs_involving(f, p, {b, a, b}) == touching({a, b}));
  // Far from both crossings: none.
  CHECK(self_intersecting_pairs_involving(f, p, {nf / 4, nf / 4 + 1}).empty());
  std::mt19937 rng(7);
  for (int size : {5, 50, 1500, nf - 10}) {
    std::vector<int> subset = every;
    std::shuffle(subset.begin(), subset.end(), rng);
    subset.resize(size);
    CAPTURE(size);
    CHECK(self_intersecting_pairs_involving(f, p, subset) == touching(subset));
  }
  CHECK_THROWS_AS(self_intersecting_pairs_involving(f, p, {nf}), std::invalid_argument);
}

TEST_CASE("metrics: the pairs involving a subset agree on touching, coplanar and degenerate pairs") {
  // The vertex pool on a coarse lattice of the brute-force test: exact contacts, shared vertices.
  std::mt19937 rng(2024);
  const auto [p, f] = lattice_soup(rng);
  std::uniform_int_distribution<int> tri(0, 299);
  const auto all = self_intersecting_pairs(f, p);
  REQUIRE(all.size() > 100);
  for (int size : {1, 10, 100}) {
    std::vector<int> subset;
    for (int k = 0; k < size; ++k) subset.push_back(tri(rng));
    CAPTURE(size);
    CHECK(self_intersecting_pairs_involving(f, p, subset) == pairs_touching(all, subset, 300));
  }
}

TEST_CASE("metrics: meshes of different topology are input errors naming both files") {
  const Mesh a = test::grid(3, 3), b = test::grid(3, 4), c = test::grid(4, 3);
  std::string m = input_error_of([&] { check_same_topology(a, "F.obj", b, "gt.obj"); });
  CHECK(contains(m, "F.obj"));
  CHECK(contains(m, "gt.obj"));
  CHECK(contains(m, "vertices"));
  // Same vertex and triangle counts, other triangles.
  m = input_error_of([&] { check_same_topology(b, "F.obj", c, "gt.obj"); });
  CHECK(contains(m, "F.obj"));
  CHECK(contains(m, "gt.obj"));
  CHECK(contains(m, "triangle 0"));

  // A triangle may start at another vertex, not turn around.
  const Points p = rows({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)});
  const Mesh t = mesh_of(p, tri_rows({{0, 1, 2}}));
  CHECK_NOTHROW(check_same_topology(t, "F.obj", mesh_of(p, tri_rows({{1, 2, 0}})), "R.obj"));
  CHECK(contains(input_error_of([&] { check_same_topology(t, "F.obj", mesh_of(p, tri_rows({{0, 2, 1}})), "R.obj"); }),
                 "R.obj"));
}

TEST_CASE("metrics: the shared face case reproduces its baselines and its known surface defects") {
  const std::string faces = test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string dir = faces + "/c01_jaw_open_A-id0_B-id1";
  const Mesh F = read_mesh(dir + "/A_neutral.obj"), G = read_mesh(dir + "/A_expr_groundtruth.obj");
  check_same_topology(F, "A_neutral.obj", G, "A_expr_groundtruth.obj");
  const nlohmann::json base = nlohmann::json::parse(std::ifstream(dir + "/case.json"))["baselines_mm"];
  // The OBJ files hold coordinates rounded to 1 um; case.json was computed before rounding.
  auto check_mm = [](const ErrorStats& s, const nlohmann::json& want) {
    CHECK(1000 * s.mean == doctest::Approx(want["mean"].get<double>()).epsilon(1e-4));
    CHECK(1000 * s.rms == doctest::Approx(want["rms"].get<double>()).epsilon(1e-4));
    CHECK(1000 * s.max == doctest::Approx(want["max"].get<double>()).epsilon(1e-4));
  };
  const Points pf = F.positions(), pg = G.positions();
  check_mm(error_stats(pf, pg), base["do_nothing_full_face"]);
  std::vector<int> narrow(6706);  // the narrow face: vertices 0..6705
  std::iota(narrow.begin(), narrow.end(), 0);
  check_mm(error_stats(pf, pg, &narrow), base["do_nothing_narrow_face"]);
  const std::vector<int> moving = moving_vertices(pf, pg, 0.001);
  CHECK(static_cast<int>(moving.size()) == base["active_vertices_gt_moves_over_1mm"].get<int>());
  check_mm(error_stats(pf, pg, &moving), base["do_nothing_active"]);

  // The model's neutral face is not clean: its lips cross each other at both mouth corners, and
  // opening the jaw unfolds them, turning 25 triangles there over. Zero is not the baseline.
  const Triangles f = F.faces();
  const auto t0 = std::chrono::steady_clock::now();
  const auto pairs = self_intersecting_pairs(f, pf);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("self_intersecting_pairs on A_neutral.obj (" << F.n_faces() << " triangles): " << pairs.size()
                                                       << " pairs in " << ms << " ms");
  CHECK(pairs.size() == 61);
  for (const auto& [i, j] : pairs) {
    std::array<Vec3, 3> s, t;
    for (int k = 0; k < 3; ++k) {
      s[k] = pf.row(f(i, k)).transpose(), t[k] = pf.row(f(j, k)).transpose();
      CHECK(std::abs(std::abs(s[k].x()) - 0.022) < 0.002);  // a mouth corner
      CHECK(std::abs(s[k].y() + 0.038) < 0.001);
    }
    CHECK(moller_meet(s, t));  // real crossings, not contacts
  }
  CHECK(count_self_intersections(f, pg) == 0);  // the open mouth parts the lips
  const std::vector<int> flips = flipped_triangles(f, pf, pg);
  CHECK(flips.size() == 25);
  for (int t : flips) CHECK(std::abs(std::abs(pf(f(t, 0), 0)) - 0.022) < 0.002);
}
