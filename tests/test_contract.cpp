// Every registered strategy, present and future, through the same invariants.
#include <doctest/doctest.h>

#include "builtin.hpp"
#include "helpers.hpp"

using namespace mimic;

namespace {

struct Fixture {
  Registry registry;
  test::SmallCase c = test::small_case(0.4);
  PointIndex index{c.F.positions()};
  IterationContext ctx;
  Fixture() {
    register_builtin_plugins(registry);
    ctx.radius = 1.5;
    ctx.base = &c.base;
    ctx.mesh_index = &index;
  }
};

}  // namespace

TEST_CASE("contract: every correspondence strategy gives valid, finite, repeatable pairs") {
  Fixture f;
  for (const auto& info : f.registry.correspondence.all()) {
    CAPTURE(info.name);
    auto s = f.registry.correspondence.create({info.name, {}});
    const auto a = s->find(f.c.F, f.c.T, f.ctx);
    const auto b = s->find(f.c.F, f.c.T, f.ctx);
    CHECK_FALSE(a.empty());
    REQUIRE(a.size() == b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      CHECK(a[i].target >= 0);
      CHECK(a[i].target < f.c.T.size());
      CHECK(a[i].vertex >= 0);
      CHECK(a[i].vertex < f.c.F.n_vertices());
      CHECK(std::isfinite(a[i].error));
      CHECK((a[i].target == b[i].target && a[i].vertex == b[i].vertex && a[i].error == b[i].error));
    }
  }
}

TEST_CASE("contract: every filter only removes pairs, repeatably") {
  Fixture f;
  std::vector<Pair> pairs;
  for (int j = 0; j < f.c.T.size(); ++j) pairs.push_back({j, (j * 7) % f.c.F.n_vertices(), 0.01 * j});
  for (const auto& info : f.registry.filter.all()) {
    CAPTURE(info.name);
    auto s = f.registry.filter.create({info.name, {}});
    std::vector<char> keep(pairs.size(), 1);
    for (size_t i = 0; i < keep.size(); i += 3) keep[i] = 0;  // already rejected upstream
    const std::vector<char> before = keep;
    s->reject(f.c.F, f.c.T, f.ctx, pairs, keep);
    std::vector<char> again = before;
    s->reject(f.c.F, f.c.T, f.ctx, pairs, again);
    CHECK(keep == again);
    for (size_t i = 0; i < keep.size(); ++i)
      if (!before[i]) CHECK(keep[i] == 0);
  }
}

TEST_CASE("contract: every deformation keeps F without constraints and moves toward its constraints") {
  Fixture f;
  for (const auto& info : f.registry.deformation.all()) {
    CAPTURE(info.name);
    auto s = f.registry.deformation.create({info.name, {}});
    s->precompute(f.c.F);
    const Points P = f.c.F.positions();
    const Points same = s->solve(f.c.F, {}, {}, f.ctx);
    CHECK((same - P).cwiseAbs().maxCoeff() < 1e-9);
    std::vector<Constraint> pc;
    for (int v = 0; v < f.c.F.n_vertices(); v += 5) pc.push_back({v, P.row(v).transpose() + Vec3(0, 0, 0.4), 1.0});
    const Points a = s->solve(f.c.F, pc, {}, f.ctx);
    const Points b = s->solve(f.c.F, pc, {}, f.ctx);
    REQUIRE(a.rows() == P.rows());
    CHECK(a.allFinite());
    CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
    double before = 0, after = 0;
    for (const auto& c : pc) {
      before += (P.row(c.vertex).transpose() - c.position).norm();
      after += (a.row(c.vertex).transpose() - c.position).norm();
    }
    CHECK(after < before);
  }
}
