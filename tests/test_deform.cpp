// The deformation strategies `arap` and `graph` on small cases whose answer is known, and
// against `laplacian` where they should behave differently (rigid motions, bends).
#include <doctest/doctest.h>

#include <cmath>

#include "builtin.hpp"
#include "helpers.hpp"

using namespace mimic;

namespace {

using test::registry;

std::unique_ptr<Deformation> make(const std::string& spec, const Mesh& F) {
  auto d = registry().deformation.create(StrategySpec::parse(spec));
  d->precompute(F);
  return d;
}

Mesh moved(const Mesh& F, const Points& P) {
  Mesh R = F;
  R.set_positions(P);
  return R;
}

// 30° about z, then a translation: the rigid motion of (c).
Points rigidly_moved(const Points& P) {
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 6, Vec3::UnitZ()).toRotationMatrix();
  Points Q(P.rows(), 3);
  for (int v = 0; v < P.rows(); ++v) Q.row(v) = (Rz * P.row(v).transpose() + Vec3(1.5, -2.0, 0.7)).transpose();
  return Q;
}

// A gently curved 41 x 41 grid, 10 units wide: at the default node radius (5 mean edge
// lengths) the graph gets about 50 nodes, as many across as a face has across a cheek.
Mesh fine_grid() {
  TriMesh m = test::grid(41, 41, 0.25).openmesh();
  for (auto vh : m.vertices()) {
    auto& p = m.point(vh);
    p[2] = 0.02 * ((p[0] - 5) * (p[0] - 5) + (p[1] - 5) * (p[1] - 5));
  }
  return Mesh(std::move(m));
}

// z grows with (x − cx)²: a smooth bend about the line x = cx.
Points bent_about(const Points& P, double amount, double cx) {
  Points Q = P;
  for (int v = 0; v < P.rows(); ++v) Q(v, 2) += amount * (P(v, 0) - cx) * (P(v, 0) - cx);
  return Q;
}

std::vector<Constraint> pin(const Points& goal, int every) {
  std::vector<Constraint> cs;
  for (int v = 0; v < goal.rows(); v += every) cs.push_back({v, goal.row(v).transpose(), 1.0});
  return cs;
}

double max_error(const Points& a, const Points& b) { return (a - b).rowwise().norm().maxCoeff(); }

// Mean relative change of the edge lengths from `P0` to `P1`.
double edge_strain(const Mesh& F, const Points& P0, const Points& P1) {
  double sum = 0;
  int count = 0;
  for (auto eh : F.openmesh().edges()) {
    const int a = eh.v0().idx(), b = eh.v1().idx();
    const double l0 = (P0.row(a) - P0.row(b)).norm(), l1 = (P1.row(a) - P1.row(b)).norm();
    sum += std::abs(l1 - l0) / l0;
    ++count;
  }
  return sum / count;
}

}  // namespace

TEST_CASE("deform: without constraints arap and graph return R exactly, even when R is not F") {
  const auto c = test::small_case();
  const Mesh R = moved(c.F, bent_about(c.F.positions(), 0.05, 5.5));
  for (const char* spec : {"arap", "graph", "graph:robust=true"}) {
    CAPTURE(spec);
    auto d = make(spec, c.F);
    const Points out = d->solve(R, {}, {}, IterationContext{});
    CHECK((out - R.positions()).cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("deform: every vertex pinned hard returns the targets") {
  const auto c = test::small_case();
  const Points P = c.F.positions();
  // ARAP takes any target at a high weight; the graph only what its nodes can express, so it
  // gets a smooth non-rigid one (a bend plus a stretch) on a grid fine enough for many nodes.
  Points wavy = P;
  for (int v = 0; v < P.rows(); ++v) wavy(v, 0) += 0.3 * std::sin(P(v, 1));
  const Points out = make("arap:weight=1000", c.F)->solve(c.F, pin(wavy, 1), {}, IterationContext{});
  CHECK(max_error(out, wavy) < 1e-4);

  const Mesh G = fine_grid();
  Points smooth = bent_about(G.positions(), 0.01, 5);
  smooth.col(1) *= 1.1;
  const Points g = make("graph:weight=1000", G)->solve(G, pin(smooth, 1), {}, IterationContext{});
  MESSAGE("pinned: arap max error " << max_error(out, wavy) << ", graph " << max_error(g, smooth));
  CHECK(max_error(g, smooth) < 0.01);  // what 50 affine nodes can express of a 10-unit bend
}

TEST_CASE("deform: arap reproduces a rigid motion of its constraints, where laplacian shears") {
  const Mesh F = test::grid(12, 12);
  const Points P = F.positions(), goal = rigidly_moved(P);
  const auto cs = pin(goal, 1);
  const Points a = make("arap", F)->solve(F, cs, {}, IterationContext{});
  const Points l = make("laplacian", F)->solve(F, cs, {}, IterationContext{});
  const double ea = max_error(a, goal), el = max_error(l, goal);
  MESSAGE("rigid motion, max error: arap " << ea << ", laplacian " << el << "; mean edge strain: arap "
                                            << edge_strain(F, P, a) << ", laplacian " << edge_strain(F, P, l));
  CHECK(ea < 0.01);  // the grid is 11 units wide and moves by about 6
  CHECK(el > 10 * ea);
  CHECK(edge_strain(F, P, a) < 1e-3);
  CHECK(edge_strain(F, P, l) > 10 * edge_strain(F, P, a));
}

TEST_CASE("deform: arap with scale=global follows a smaller copy of its constraints, which scale=fixed resists") {
  // A curved grid pinned at every fifth vertex to a copy 0.8 times its size, turned and moved:
  // the one global scale makes that copy cost nothing; F's own size has to stretch toward it.
  const Mesh F = fine_grid();
  const Points P = F.positions();
  Points goal = rigidly_moved(P);
  const Vec3 c = goal.colwise().mean().transpose();
  for (int v = 0; v < goal.rows(); ++v) goal.row(v) = (c + 0.8 * (goal.row(v).transpose() - c)).transpose();
  const auto cs = pin(goal, 5);
  const Points g = make("arap:scale=global,iterations=30", F)->solve(F, cs, {}, IterationContext{});
  const Points f = make("arap:iterations=30", F)->solve(F, cs, {}, IterationContext{});
  const double eg = max_error(g, goal), ef = max_error(f, goal);
  MESSAGE("0.8 times smaller copy, max error: scale=global " << eg << ", fixed " << ef);
  CHECK(eg < 0.01);  // the grid is 10 units wide
  CHECK(ef > 10 * eg);
  // Without pairs (the base points' warm start) the scale stays F's: a few points would set it.
  const Points w = make("arap:scale=global,iterations=30", F)->solve(F, {}, cs, IterationContext{});
  CHECK(w == make("arap:iterations=30", F)->solve(F, {}, cs, IterationContext{}));
}

TEST_CASE("deform: pulling one corner of a grid stretches its edges less with arap than with laplacian") {
  const Mesh F = test::grid(12, 12);
  const Points P = F.positions();
  // The row y = 0 stays; the far corner goes where turning the grid 60° about that row takes it,
  // which a sheet can reach by bending without stretching.
  std::vector<Constraint> cs;
  for (int x = 0; x < 12; ++x) cs.push_back({x, P.row(x).transpose(), 1.0});
  const int corner = 12 * 12 - 1;
  cs.push_back({corner, Vec3(11, 11 * std::cos(M_PI / 3), 11 * std::sin(M_PI / 3)), 1.0});
  const Points a = make("arap", F)->solve(F, cs, {}, IterationContext{});
  const Points l = make("laplacian", F)->solve(F, cs, {}, IterationContext{});
  const double sa = edge_strain(F, P, a), sl = edge_strain(F, P, l);
  MESSAGE("corner pull, mean edge strain: arap " << sa << ", laplacian " << sl);
  CHECK(sa < sl);
  // Both still move the corner most of the way.
  const double start = (P.row(corner).transpose() - cs.back().position).norm();
  for (const auto& [name, R] : {std::pair<const char*, const Points&>{"arap", a}, {"laplacian", l}}) {
    CAPTURE(name);
    CHECK((R.row(corner).transpose() - cs.back().position).norm() < 0.5 * start);
  }
}

TEST_CASE("deform: graph reproduces a rigid motion of its constraints and follows a smooth bend") {
  const Mesh F = fine_grid();
  const Points P = F.positions();
  auto g = make("graph", F);
  const Points goal = rigidly_moved(P);
  const Points r = g->solve(F, pin(goal, 3), {}, IterationContext{});
  MESSAGE("rigid motion, max error: graph " << max_error(r, goal));
  CHECK(max_error(r, goal) < 0.01);  // the grid moves by about 5
  CHECK(edge_strain(F, P, r) < 1e-3);

  const Points bend = bent_about(P, 0.01, 5);  // the sides rise by 0.25
  const double amplitude = (bend - P).rowwise().norm().maxCoeff();
  const Points b = g->solve(F, pin(bend, 2), {}, IterationContext{});
  const double mean = (b - bend).rowwise().norm().mean(), worst = max_error(b, bend);
  MESSAGE("bend of " << amplitude << ": graph error mean " << mean << ", max " << worst);
  CHECK(mean < 0.05 * amplitude);
  CHECK(worst < 0.25 * amplitude);  // the worst is at the free boundary
  // The vertices without a constraint follow as well as the pinned ones.
  double free_mean = 0;
  int free = 0;
  for (int v = 1; v < P.rows(); v += 2) free_mean += (b.row(v) - bend.row(v)).norm(), ++free;
  CHECK(free_mean / free < 0.05 * amplitude);
}

TEST_CASE("deform: robust graph ignores one gross outlier that plain least squares follows") {
  const Mesh F = fine_grid();
  const Points P = F.positions();
  const Points bend = bent_about(P, 0.01, 5);
  const auto clean = pin(bend, 3);
  auto dirty = clean;
  const int bad = static_cast<int>(dirty.size()) / 2;  // near the middle; 3 units off the surface
  dirty[bad].position += Vec3(0, 0, 3);
  // The outlier's effect: how far it moves the result from what the clean constraints give.
  auto effect = [&](const std::string& spec) {
    auto g = make(spec, F);
    return max_error(g->solve(F, dirty, {}, IterationContext{}), g->solve(F, clean, {}, IterationContext{}));
  };
  const double plain = effect("graph"), robust = effect("graph:robust=true");
  MESSAGE("outlier effect: plain " << plain << ", robust " << robust);
  CHECK(plain > 0.1);
  CHECK(robust < 0.05 * plain);
  // Without outliers the Welsch weights barely change the answer.
  auto plain_g = make("graph", F), robust_g = make("graph:robust=true", F);
  CHECK(max_error(robust_g->solve(F, clean, {}, IterationContext{}), plain_g->solve(F, clean, {}, IterationContext{})) < 0.01);
}
