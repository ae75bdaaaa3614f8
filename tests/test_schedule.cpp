// Scheduler options that decide how base points drive R: the warm start and base-point
// patches; the alignment's choice of points; and the guard on a transferred result.
#include <doctest/doctest.h>

#include "builtin.hpp"
#include "helpers.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/eval/metrics.hpp"
#include "mimic/fit/scheduler.hpp"
#include "mimic/geometry/crossings.hpp"
#include "mimic/fit/guard.hpp"

using namespace mimic;

namespace {

using test::registry;

Pipeline pipeline(const std::string& spec) { return make_pipeline(registry(), PipelineSpec::parse(spec)); }

// Base points at vertices `ids` of F, each asking for its vertex moved by `move`.
BasePoints moved_base(const Mesh& F, const std::vector<int>& ids, const Vec3& move) {
  BasePoints b;
  b.ref_vertex = ids;
  b.ref_anchor.resize(ids.size(), 3);
  b.target.resize(ids.size(), 3);
  b.names.assign(ids.size(), "");
  for (size_t l = 0; l < ids.size(); ++l) {
    b.ref_anchor.row(l) = F.position(ids[l]).transpose();
    b.target.row(l) = (F.position(ids[l]) + move).transpose();
  }
  return b;
}

Target cloud_of(const Points& P) {
  Target T;
  T.points = P;
  T.normals = Points::Zero(P.rows(), 3);
  T.normals.col(2).setOnes();
  T.build_index();
  return T;
}

// The border vertices of a w x h test::grid.
std::vector<int> border_of(int w, int h) {
  std::vector<int> ids;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x == 0 || y == 0 || x == w - 1 || y == h - 1) ids.push_back(y * w + x);
  return ids;
}

}  // namespace

TEST_CASE("warm start: base points carry R along the surface where nearest points cannot") {
  // T is F slid 3 units along x in its own plane. Nearest-point pairs see no motion (every
  // vertex already has a point under it); the base points know the slide.
  const Mesh F = test::grid(16, 16);
  Points slid = F.positions();
  slid.col(0).array() += 3.0;
  const Target T = cloud_of(slid);
  const BasePoints base = moved_base(F, {17, 30, 225, 238, 119}, Vec3(3, 0, 0));
  double err[2];
  for (bool warm : {false, true}) {
    SchedulerOptions o;
    o.warm_start = warm;
    o.radius = 1.5;
    Scheduler s(pipeline("closest:direction=mesh+laplacian:weight=1,base_weight=1"), o);
    const TransferResult r = s.run(F, T, base);
    err[warm] = (r.positions - slid).rowwise().norm().mean();
  }
  MESSAGE("mean error without / with warm start: " << err[0] << " / " << err[1]);
  CHECK(err[1] < 0.5 * err[0]);
  CHECK(err[1] < 0.5);
}

TEST_CASE("base rings: a base point moves its patch, not a lone vertex") {
  const Mesh F = test::grid(15, 15);
  const int c = 7 * 15 + 7;
  const BasePoints base = moved_base(F, {c}, Vec3(0, 0, 1));
  const std::vector<int> rim = border_of(15, 15);
  Points held(rim.size(), 3);  // T is F's border: pairs hold it in place
  for (size_t i = 0; i < rim.size(); ++i) held.row(i) = F.positions().row(rim[i]);
  const Target T = cloud_of(held);
  double ring_lift[2];
  for (int rings : {0, 1}) {
    SchedulerOptions o;
    o.iterations = 1;
    o.radius = 0.1;  // only the border's own points are that near
    o.base_rings = rings;
    o.guard = false;
    o.warm_start = false;  // its solve has no pairs to hold the border
    Scheduler s(pipeline("closest:direction=mesh+laplacian:base_weight=10"), o);
    const Points R = s.run(F, T, base).positions;
    CHECK(R(c, 2) > 0.9);
    ring_lift[rings] = R(c + 1, 2);  // a 1-ring neighbour
  }
  CHECK(ring_lift[0] < 0.9);  // the neighbours lag: a spike
  CHECK(ring_lift[1] > 0.95);  // the patch moved together
}

TEST_CASE("edge unit face: a mesh four times as dense fits as the coarse one does; counted in its own edges it does not") {
  // One square at two densities, spacing 1 and 1/4: coarse vertex (x, y) is fine vertex (4x, 4y).
  // T samples a bump above it, the base points lift five spots onto the bump.
  const int n = 13, m = 4 * (n - 1) + 1;
  const Mesh coarse = test::grid(n, n, 1.0), fine = test::grid(m, m, 0.25);
  auto bump = [](double x, double y) { return 2.0 * std::exp(-((x - 6) * (x - 6) + (y - 6) * (y - 6)) / 8.0); };
  Points cloud(25 * 25, 3);
  for (int i = 0; i < 25 * 25; ++i) cloud.row(i) << 0.5 * (i % 25), 0.5 * (i / 25), bump(0.5 * (i % 25), 0.5 * (i / 25));
  const Target T = cloud_of(cloud);
  auto base_on = [&](const Mesh& F, int side, int per_unit) {
    BasePoints b = moved_base(F, {}, Vec3::Zero());
    for (auto [x, y] : std::vector<std::pair<int, int>>{{2, 2}, {10, 2}, {6, 6}, {2, 10}, {10, 10}}) {
      b.ref_vertex.push_back(per_unit * y * side + per_unit * x);
      b.names.push_back("");
    }
    b.ref_anchor.resize(5, 3), b.target.resize(5, 3);
    for (int l = 0; l < 5; ++l) {
      const Vec3 p = F.position(b.ref_vertex[l]);
      b.ref_anchor.row(l) = p.transpose();
      b.target.row(l) << p.x(), p.y(), bump(p.x(), p.y());
    }
    return b;
  };
  double gap[2];  // mean distance of the fine fit's coarse vertices from the coarse fit: mesh, face
  for (const std::string unit : {"mesh", "face"}) {
    SchedulerOptions o;
    o.iterations = 3;
    o.pull = "plane";  // a vertex does not slide to a target point four fine vertices share
    o.base_rings = 0;  // rings are the mesh's: 3 of them cover 16 times the area on the coarse one
    o.edge_unit = unit;
    auto fit = [&](const Mesh& F, int side, int per_unit) {
      Scheduler s(pipeline("closest:direction=mesh+laplacian:unmatched=hold,weight=0.03,base_weight=10,stay=0.005"), o);
      return s.run(F, T, base_on(F, side, per_unit)).positions;
    };
    const Points R = fit(coarse, n, 1), Rf = fit(fine, m, 4);
    double sum = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) sum += (Rf.row(4 * y * m + 4 * x) - R.row(y * n + x)).norm();
    gap[unit == "face"] = sum / (n * n);
  }
  MESSAGE("coarse and fine fits apart by " << gap[0] << " (mesh edges) and " << gap[1] << " (face edges)");
  CHECK(gap[1] < 0.05);
  CHECK(gap[1] < 0.3 * gap[0]);
}

TEST_CASE("base points: select by id, by name pattern, or all; only usable ones") {
  BasePoints b;
  b.ref_vertex = {0, 1, 2, 3, 4};
  b.ref_anchor = Points::Zero(5, 3);
  b.target = Points::Zero(5, 3);
  b.target.row(3).setConstant(std::numeric_limits<double>::quiet_NaN());
  b.names = {"nose_tip", "L_eye_outer_corner", "mouth_L_corner", "nose_bridge", "R_eye_inner_corner"};
  CHECK(b.select("all") == std::vector<int>{0, 1, 2, 4});
  CHECK(b.select(kStableBasePoints) == std::vector<int>{0, 1, 4});  // nose_bridge has no target
  CHECK(b.select("2,mouth*,7") == std::vector<int>{2});
  CHECK(b.select("lips*").empty());
}

TEST_CASE("guard_toward keeps a transferred shape from crossing itself, and leaves a clean one alone") {
  // A strip folded so that its far half passes through its near half, were it moved fully.
  const Mesh F = test::grid(12, 3);
  Points to = F.positions();
  for (int v = 0; v < to.rows(); ++v)
    if (to(v, 0) > 5.5) to(v, 0) = 11.0 - to(v, 0) - 0.5, to(v, 2) = (to(v, 1) - 1.0) * 0.8 + 0.0;
  const Triangles faces = F.faces();
  REQUIRE(!self_intersecting_pairs(faces, to).empty());
  int held = 0;
  const Points R = guard_toward(F, F.positions(), to, 0, false, &held);
  CHECK(self_intersecting_pairs(faces, R).empty());
  CHECK(held > 0);
  Points lifted = F.positions();
  lifted.col(2).array() += 0.3;
  CHECK((guard_toward(F, F.positions(), lifted, 2, true, &held) - lifted).norm() == 0.0);
  CHECK(held == 0);
}

TEST_CASE("untangle: two sheets in contact that a transfer presses through each other move together instead") {
  // Two 9 x 9 sheets 0.1 apart, facing each other (lips closed at a corner). The transfer lifts a
  // bump of the lower sheet 0.3 into the upper one and shifts the whole upper sheet sideways.
  TriMesh m;
  const int w = 9;
  std::vector<TriMesh::VertexHandle> v;
  for (int s = 0; s < 2; ++s)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) v.push_back(m.add_vertex(TriMesh::Point(x, y, 0.1 * s)));
  for (int s = 0; s < 2; ++s)
    for (int y = 0; y + 1 < w; ++y)
      for (int x = 0; x + 1 < w; ++x) {
        const int o = s * w * w, a = o + y * w + x, b = a + 1, c = a + w, d = c + 1;
        if (s == 0) m.add_face(v[a], v[b], v[d]), m.add_face(v[a], v[d], v[c]);
        else m.add_face(v[a], v[d], v[b]), m.add_face(v[a], v[c], v[d]);  // facing down
      }
  const Mesh F(std::move(m));
  const Points P = F.positions();
  Points to = P;
  for (int i = 0; i < 2 * w * w; ++i) {
    if (i < w * w) {
      const double r2 = (P(i, 0) - 4) * (P(i, 0) - 4) + (P(i, 1) - 4) * (P(i, 1) - 4);
      to(i, 2) += 0.3 * std::exp(-r2 / 2.0);
    } else {
      to(i, 0) += 0.25;
    }
  }
  const Triangles faces = F.faces();
  REQUIRE(self_intersecting_pairs(faces, P).empty());
  REQUIRE(!self_intersecting_pairs(faces, to).empty());
  int moved = 0;
  const Points R = untangle(F, to, 100, &moved);
  CHECK(self_intersecting_pairs(faces, R).empty());
  CHECK(moved > 0);
  CHECK(moved < w * w);  // around the bump only
  int kept = 0;
  for (int i = 0; i < R.rows(); ++i) kept += R.row(i) == to.row(i);
  CHECK(kept == R.rows() - moved);  // the untouched vertices keep their offsets exactly
  // Holding back instead (the guard alone) leaves the result farther from what was asked.
  const Points G = guard_toward(F, P, to, 0, false);
  REQUIRE(self_intersecting_pairs(faces, G).empty());
  MESSAGE("distance to the asked shape: untangle " << (R - to).norm() << ", guard " << (G - to).norm());
  CHECK((R - to).norm() < (G - to).norm());
  // Nothing to do: returned as it is.
  CHECK((untangle(F, P, 100, &moved) - P).norm() == 0.0);
  CHECK(moved == 0);
}

TEST_CASE("align_to_neutral: ICP follows the head between B's two views, not a static background") {
  // The neutral view sees the head's surface and a wall behind it. In the expression view the
  // head has moved a little and the wall has not (a fixed camera); the wall has more points.
  // The base points carry no sign of the head's motion, so ICP alone must find it.
  const test::SmallCase c = test::small_case();
  auto surface = [](double x, double y) { return 0.02 * ((x - 5.5) * (x - 5.5) + (y - 5.5) * (y - 5.5)); };
  Points head(45 * 45, 3), wall(60 * 60, 3);
  for (int i = 0; i < 45; ++i)
    for (int j = 0; j < 45; ++j) head.row(45 * i + j) << 0.25 * i, 0.25 * j, surface(0.25 * i, 0.25 * j);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) wall.row(60 * i + j) << -10 + 0.5 * i, -10 + 0.5 * j, -6.0;
  Similarity moved;
  moved.rotation = Eigen::AngleAxisd(0.02, Vec3(0.3, 1, 0.2).normalized()).toRotationMatrix();
  moved.translation = Vec3(0.1, -0.05, 0.08);
  auto view = [&](bool expression) {
    Inputs in;
    in.F = c.F;
    in.base = c.base;
    in.T.points.resize(head.rows() + wall.rows(), 3);
    for (int k = 0; k < head.rows(); ++k)
      in.T.points.row(k) = (expression ? moved.apply(head.row(k).transpose()) : Vec3(head.row(k).transpose())).transpose();
    in.T.points.bottomRows(wall.rows()) = wall;
    in.T.estimate_normals(12, Vec3(5.5, 5.5, 30.0));
    in.T.build_index();
    return in;
  };
  const Inputs neutral = view(false);
  JobOptions opt;
  opt.align_points = "all";
  for (int icp : {0, 30}) {
    Inputs expr = view(true);
    opt.neutral_icp = icp;
    align_to_neutral(expr, neutral, opt);
    double worst = 0;
    for (int k = 0; k < head.rows(); ++k) worst = std::max(worst, (expr.T.points.row(k) - head.row(k)).norm());
    CAPTURE(icp);
    MESSAGE("ICP rounds " << icp << ": head points off by up to " << worst);
    if (icp == 0) CHECK(worst > 0.1);
    else CHECK(worst < 1e-3);
  }
}
