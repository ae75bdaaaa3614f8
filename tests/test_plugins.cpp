// Each built-in strategy on small cases whose answer is known.
#include <doctest/doctest.h>

#include "builtin.hpp"
#include "helpers.hpp"

using namespace mimic;

namespace {

using test::registry;

IterationContext context(const test::SmallCase& c, const PointIndex& mesh_index, double radius) {
  IterationContext ctx;
  ctx.radius = radius;
  ctx.base = &c.base;
  ctx.mesh_index = &mesh_index;
  return ctx;
}

}  // namespace

TEST_CASE("ratio: E' is 0 for identical faces, and each point finds its own vertex") {
  const auto c = test::small_case();
  const PointIndex index(c.F.positions());
  auto ratio = registry().correspondence.create(StrategySpec::parse("ratio"));
  const auto pairs = ratio->find(c.F, c.T, context(c, index, 1.5));  // neighbours are candidates too
  REQUIRE(pairs.size() == static_cast<size_t>(c.T.size()));
  for (const Pair& p : pairs) {
    CHECK(p.vertex == p.target);
    CHECK(p.error == doctest::Approx(0.0).epsilon(1e-9));
  }
}

TEST_CASE("ratio: no vertex within D means no correspondence; max_error bounds E'") {
  auto c = test::small_case(5.0);  // T floats 5 units above F
  const PointIndex index(c.F.positions());
  auto ratio = registry().correspondence.create(StrategySpec::parse("ratio"));
  CHECK(ratio->find(c.F, c.T, context(c, index, 1.0)).empty());
  CHECK_FALSE(ratio->find(c.F, c.T, context(c, index, 6.0)).empty());
  auto strict = registry().correspondence.create(StrategySpec::parse("ratio:max_error=0"));
  c = test::small_case(0.3);
  const auto pairs = strict->find(c.F, c.T, context(c, index, 1.5));
  for (const Pair& p : pairs) CHECK(p.error == 0.0);
}

TEST_CASE("crossing: keeps a parallel pair, rejects a back-facing one") {
  const Mesh F = test::grid(3, 3);  // z = 0, normals +z
  Target T;
  T.points.resize(2, 3);
  T.points << 1, 1, 0.5, 1, 1, 0.5;
  T.normals.resize(2, 3);
  T.normals << 0, 0, 1,  // same way as the grid: parallel surfaces
      0, 0, -1;          // facing the grid across the gap
  T.build_index();
  IterationContext ctx;
  ctx.radius = 1.0;
  auto crossing = registry().filter.create(StrategySpec::parse("crossing"));
  std::vector<Pair> pairs{{0, 4, 0}, {1, 4, 0}};
  std::vector<char> keep{1, 1};
  crossing->reject(F, T, ctx, pairs, keep);
  CHECK(keep[0] == 1);
  CHECK(keep[1] == 0);
}

TEST_CASE("laplacian: no constraints returns F; every vertex pinned hard returns the targets") {
  const auto c = test::small_case();
  auto lap = registry().deformation.create(StrategySpec::parse("laplacian"));
  lap->precompute(c.F);
  IterationContext ctx;
  const Points same = lap->solve(c.F, {}, {}, ctx);
  CHECK((same - c.F.positions()).cwiseAbs().maxCoeff() < 1e-12);

  auto hard = registry().deformation.create(StrategySpec::parse("laplacian:weight=1000"));
  hard->precompute(c.F);
  std::vector<Constraint> all;
  Points goal = c.F.positions();
  for (int v = 0; v < c.F.n_vertices(); ++v) {
    goal(v, 0) += 0.3 * std::sin(goal(v, 1));  // a wavy, non-rigid target
    all.push_back({v, goal.row(v).transpose(), 1.0});
  }
  const Points out = hard->solve(c.F, all, {}, ctx);
  CHECK((out - goal).cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("laplacian: one pulled vertex drags its neighbourhood smoothly, far vertices stay") {
  const auto c = test::small_case();
  auto lap = registry().deformation.create(StrategySpec::parse("laplacian"));
  lap->precompute(c.F);
  const Vec3 goal = c.F.position(66) + Vec3(0, 0, 1);
  const Points out = lap->solve(c.F, {{66, goal, 1.0}}, {}, IterationContext{});
  const double moved = out(66, 2) - c.F.position(66).z();
  const double neighbour = out(67, 2) - c.F.position(67).z();
  const double corner = std::abs(out(0, 2) - c.F.position(0).z());
  CHECK(moved > 0.1);
  CHECK(neighbour > 0.0);
  CHECK(neighbour < moved);
  CHECK(corner < neighbour);
}
