// The closest and normal correspondence strategies and the distance, normal_angle, one_to_one
// and boundary filters, on small hand-made cases whose answer is known.
#include <doctest/doctest.h>

#include <set>

#include "builtin.hpp"
#include "helpers.hpp"

using namespace mimic;

namespace {

using test::registry;

// A target of the given points, every normal +z (the grids' own normal) unless given.
Target cloud(const std::vector<Vec3>& pts, const std::vector<Vec3>& normals = {}) {
  Target T;
  T.points.resize(static_cast<int>(pts.size()), 3);
  T.normals.resize(static_cast<int>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    T.points.row(i) = pts[i].transpose();
    T.normals.row(i) = (normals.empty() ? Vec3(0, 0, 1) : normals[i].normalized()).transpose();
  }
  T.build_index();
  return T;
}

// F's vertices moved by `offset`, plus `extra` points.
Target shifted(const Mesh& F, const Vec3& offset, const std::vector<Vec3>& extra = {}) {
  std::vector<Vec3> pts;
  for (int v = 0; v < F.n_vertices(); ++v) pts.push_back(F.position(v) + offset);
  pts.insert(pts.end(), extra.begin(), extra.end());
  return cloud(pts);
}

IterationContext context(const PointIndex& mesh_index, double radius) {
  IterationContext ctx;
  ctx.radius = radius;
  ctx.mesh_index = &mesh_index;
  return ctx;
}

std::vector<Pair> find(const std::string& spec, const Mesh& R, const Target& T, double radius) {
  const PointIndex index(R.positions());
  return registry().correspondence.create(StrategySpec::parse(spec))->find(R, T, context(index, radius));
}

std::vector<char> filter(const std::string& spec, const Mesh& R, const Target& T,
                         const std::vector<Pair>& pairs, double relax = 1.0) {
  IterationContext ctx;
  ctx.radius = 1.0;
  ctx.relax = relax;
  ctx.relaxed = relax != 1.0;
  std::vector<char> keep(pairs.size(), 1);
  registry().filter.create(StrategySpec::parse(spec))->reject(R, T, ctx, pairs, keep);
  return keep;
}

const Pair* pair_of_vertex(const std::vector<Pair>& pairs, int v) {
  for (const Pair& p : pairs)
    if (p.vertex == v) return &p;
  return nullptr;
}

}  // namespace

TEST_CASE("strategies: closest (target) finds the vertex right below each point, none beyond D") {
  const Mesh F = test::grid(5, 5);
  // Every vertex has a point 0.3 above it, shifted a little sideways; one point floats far away.
  const Target T = shifted(F, Vec3(0.1, -0.05, 0.3), {Vec3(2, 2, 5)});
  const auto pairs = find("closest", F, T, 0.5);
  REQUIRE(pairs.size() == static_cast<size_t>(F.n_vertices()));  // not the floating point
  for (const Pair& p : pairs) {
    CHECK(p.vertex == p.target);
    CHECK(p.error == doctest::Approx(Vec3(0.1, -0.05, 0.3).norm()));
  }
  CHECK(find("closest", F, T, 0.2).empty());  // everything is farther than D
}

TEST_CASE("strategies: closest direction=mesh gives one pair per vertex; both has no duplicates") {
  const Mesh F = test::grid(5, 5);
  // A target twice as dense as the mesh, 0.2 above it: points (x/2, y/2, 0.2).
  std::vector<Vec3> pts;
  for (int y = 0; y <= 8; ++y)
    for (int x = 0; x <= 8; ++x) pts.push_back(Vec3(0.5 * x, 0.5 * y, 0.2));
  const Target T = cloud(pts);
  const double D = 0.8;

  const auto mesh = find("closest:direction=mesh", F, T, D);
  REQUIRE(mesh.size() == static_cast<size_t>(F.n_vertices()));
  std::set<int> vertices;
  for (const Pair& p : mesh) {
    vertices.insert(p.vertex);
    CHECK((T.points.row(p.target).transpose() - F.position(p.vertex)).norm() == doctest::Approx(0.2));
    CHECK(p.error == doctest::Approx(0.2));
  }
  CHECK(vertices.size() == mesh.size());

  const auto target = find("closest:direction=target", F, T, D);
  CHECK(target.size() == pts.size());  // every point is within D of some vertex

  const auto both = find("closest:direction=both", F, T, D);
  std::set<std::pair<int, int>> unique;
  for (const Pair& p : both) unique.insert({p.target, p.vertex});
  CHECK(unique.size() == both.size());
  std::set<std::pair<int, int>> expected;
  for (const Pair& p : target) expected.insert({p.target, p.vertex});
  for (const Pair& p : mesh) expected.insert({p.target, p.vertex});
  CHECK(unique == expected);
  // Each mesh pair's target is a point right above a vertex, whose own nearest vertex is that
  // vertex: all of them are duplicates.
  CHECK(both.size() == target.size());
}

TEST_CASE("strategies: normal shooting takes the point along the normal, not the nearer one aside") {
  const Mesh F = test::grid(5, 5);  // z = 0, normals +z; vertex 12 is (2, 2, 0)
  const Target T = cloud({Vec3(2.02, 2, 0.4),    // 0: straight above vertex 12, nearly on the line
                          Vec3(2.3, 2, 0.05)});  // 1: nearer to vertex 12 (0.30 vs 0.40), but aside
  const auto pairs = find("normal:lateral=0.1,max_distance=1", F, T, 1.0);
  const Pair* p = pair_of_vertex(pairs, 12);
  REQUIRE(p);
  CHECK(p->target == 0);
  CHECK(p->error == doctest::Approx(0.4));
  for (const Pair& q : pairs) CHECK(q.target != 1);  // nothing has it within 0.1 of its normal line
  // Closest point would have taken the one aside.
  CHECK(pair_of_vertex(find("closest:direction=mesh", F, T, 1.0), 12)->target == 1);

  // Beyond max_distance: nothing. max_distance=0 means D.
  CHECK(pair_of_vertex(find("normal:lateral=0.1,max_distance=0.3", F, T, 1.0), 12) == nullptr);
  CHECK(pair_of_vertex(find("normal:lateral=0.1", F, T, 0.3), 12) == nullptr);
  CHECK(pair_of_vertex(find("normal:lateral=0.1", F, T, 0.5), 12) != nullptr);
}

TEST_CASE("strategies: normal shooting looks both ways and takes the first surface it meets") {
  const Mesh F = test::grid(5, 5);
  // Below vertex 12, slightly off the line; and a second sheet farther up, exactly on the line.
  const Target T = cloud({Vec3(2.05, 2, -0.3), Vec3(2, 2, 0.9)});
  const auto pairs = find("normal:lateral=0.1", F, T, 1.0);
  const Pair* p = pair_of_vertex(pairs, 12);
  REQUIRE(p);
  CHECK(p->target == 0);
  CHECK(p->error == doctest::Approx(0.3));
}

TEST_CASE("strategies: normal shooting with its defaults pairs each vertex with the point above it") {
  const auto c = test::small_case(0.4);  // T is F moved 0.4 along z; lateral = spacing 1
  const PointIndex index(c.F.positions());
  IterationContext ctx = context(index, 1.5);
  const auto pairs = registry().correspondence.create(StrategySpec::parse("normal"))->find(c.F, c.T, ctx);
  REQUIRE(pairs.size() == static_cast<size_t>(c.F.n_vertices()));
  for (const Pair& p : pairs) {
    CHECK(p.target == p.vertex);
    CHECK(p.error == doctest::Approx(0.4 * c.F.normal(p.vertex).z()));
  }
}

TEST_CASE("strategies: distance rejects the one outlier by k times the median, or by max") {
  const Mesh F = test::grid(3, 3);
  const std::vector<double> gap{0.1, 0.12, 0.1, 0.11, 1.0, 0.09};
  std::vector<Vec3> pts;
  std::vector<Pair> pairs;
  for (int i = 0; i < 6; ++i) {
    pts.push_back(F.position(i) + Vec3(0, 0, gap[i]));
    pairs.push_back({i, i, 0.0});
  }
  const Target T = cloud(pts);
  const std::vector<char> all{1, 1, 1, 1, 1, 1}, outlier_gone{1, 1, 1, 1, 0, 1};
  CHECK(filter("distance", F, T, pairs) == outlier_gone);               // k = 3: bound 0.315
  CHECK(filter("distance", F, T, pairs, 4.0) == all);                   // relaxed: bound 1.26
  CHECK(filter("distance:k=0", F, T, pairs) == all);                    // no bound at all
  CHECK(filter("distance:k=0,max=0.5", F, T, pairs) == outlier_gone);   // absolute
  CHECK(filter("distance:k=0,max=0.5", F, T, pairs, 2.5) == all);       // relaxed: 1.25
  CHECK(filter("distance:k=20,max=0.105", F, T, pairs) == std::vector<char>{1, 0, 1, 0, 0, 1});  // both: the smaller
  // The median is of the pairs still kept: with the small ones already gone, 1.0 is no outlier.
  IterationContext ctx;
  std::vector<char> keep{0, 0, 0, 1, 1, 0};
  registry().filter.create(StrategySpec::parse("distance"))->reject(F, T, ctx, pairs, keep);
  CHECK(keep == std::vector<char>{0, 0, 0, 1, 1, 0});
}

TEST_CASE("strategies: normal_angle keeps parallel normals and rejects opposite ones") {
  const Mesh F = test::grid(3, 3);  // normals +z
  const Vec3 q = F.position(4) + Vec3(0, 0, 0.2);
  const Target T = cloud({q, q, q, q}, {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 1), Vec3(1, 0, 0)});
  const std::vector<Pair> pairs{{0, 4, 0}, {1, 4, 0}, {2, 4, 0}, {3, 4, 0}};  // 0°, 180°, 45°, 90°
  CHECK(filter("normal_angle", F, T, pairs) == std::vector<char>{1, 0, 1, 0});
  CHECK(filter("normal_angle:max_angle=30", F, T, pairs) == std::vector<char>{1, 0, 0, 0});
  CHECK(filter("normal_angle:max_angle=100", F, T, pairs) == std::vector<char>{1, 0, 1, 1});
  CHECK(filter("normal_angle", F, T, pairs, 3.0) == std::vector<char>{1, 0, 1, 0});  // not relaxed
}

TEST_CASE("strategies: one_to_one best keeps the lowest error per vertex, per target on request") {
  const Mesh F = test::grid(3, 3);
  const Target T = cloud({Vec3(0, 0, 0.1), Vec3(1, 0, 0.1), Vec3(2, 0, 0.1), Vec3(0, 1, 0.1)});
  // Vertex 4: three pairs; vertex 5: two pairs sharing target 0 with vertex 4; vertex 6: one.
  const std::vector<Pair> pairs{{1, 4, 0.3}, {0, 4, 0.1}, {2, 4, 0.2}, {0, 5, 0.05}, {1, 5, 0.4}, {3, 6, 0.7}};
  CHECK(filter("one_to_one", F, T, pairs) == std::vector<char>{0, 1, 0, 1, 0, 1});
  // per_target: (0,5) takes target 0 from vertex 4, which falls back to its next best (2,4).
  CHECK(filter("one_to_one:per_target=true", F, T, pairs) == std::vector<char>{0, 0, 1, 1, 0, 1});
  // Ties go to the earlier pair.
  CHECK(filter("one_to_one", F, T, {{0, 4, 0.1}, {1, 4, 0.1}}) == std::vector<char>{1, 0});
}

TEST_CASE("strategies: one_to_one average drops the targets far from a vertex's others") {
  const Mesh F = test::grid(3, 3);
  const Vec3 c = F.position(4) + Vec3(0, 0, 0.2);
  // Five targets in a small patch around vertex 4 and one on another sheet 1.5 away.
  const Target T = cloud({c + Vec3(0.1, 0, 0), c + Vec3(-0.1, 0, 0), c + Vec3(0, 0.1, 0), c + Vec3(0, -0.1, 0), c,
                          c + Vec3(0.2, 0, 1.5), F.position(0), F.position(0) + Vec3(2, 0, 0)});
  std::vector<Pair> pairs;
  for (int j = 0; j < 6; ++j) pairs.push_back({j, 4, 0.1 * (j + 1)});
  pairs.push_back({6, 0, 0.0});  // vertex 0: only two pairs, no majority: both stay
  pairs.push_back({7, 0, 0.0});
  CHECK(filter("one_to_one:keep=average", F, T, pairs) == std::vector<char>{1, 1, 1, 1, 1, 0, 1, 1});
  // The same with keep=best leaves one pair per vertex.
  CHECK(filter("one_to_one", F, T, pairs) == std::vector<char>{1, 0, 0, 0, 0, 0, 1, 0});
  // per_target in average mode: a target keeps only its best vertex, then each vertex is trimmed.
  std::vector<Pair> shared = pairs;
  shared.push_back({0, 1, 0.01});  // target 0 fits vertex 1 better than vertex 4
  CHECK(filter("one_to_one:keep=average,per_target=true", F, T, shared) ==
        std::vector<char>{0, 1, 1, 1, 1, 0, 1, 1, 1});
}

TEST_CASE("strategies: boundary drops pairs at the mesh's border vertices and at border pixels") {
  const Mesh F = test::grid(3, 3);  // vertex 4 is the only interior one
  Target T = cloud({Vec3(1, 1, 0.1), Vec3(0, 0, 0.1), Vec3(1.1, 1, 0.1)});
  const std::vector<Pair> pairs{{0, 4, 0}, {1, 0, 0}, {2, 4, 0}};
  CHECK(filter("boundary", F, T, pairs) == std::vector<char>{1, 0, 1});  // borders unknown
  T.on_border = {0, 0, 1};
  CHECK(filter("boundary", F, T, pairs) == std::vector<char>{1, 0, 0});
  CHECK(filter("boundary:mesh=false", F, T, pairs) == std::vector<char>{1, 1, 0});
  CHECK(filter("boundary:target=false", F, T, pairs) == std::vector<char>{1, 0, 1});
  CHECK(filter("boundary:mesh=false,target=false", F, T, pairs) == std::vector<char>{1, 1, 1});
}
