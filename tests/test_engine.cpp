// The engine's parts: parameters, registry, kd-tree, mesh facade, base points, I/O, scheduler.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "builtin.hpp"
#include "helpers.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/strategy/registry.hpp"

using namespace mimic;

TEST_CASE("params: defaults, overrides, and errors that list what is valid") {
  const std::vector<ParamSpec> specs{{"weight", ParamType::Double, "10", "w"},
                                     {"mode", ParamType::Choice, "best", "m", {"best", "mean"}},
                                     {"n", ParamType::Int, "3", "n"}};
  Params p("s", specs, {{"weight", "2.5"}});
  CHECK(p.get_double("weight") == 2.5);
  CHECK(p.get_string("mode") == "best");
  CHECK(p.get_int("n") == 3);
  try {
    Params("s", specs, {{"wieght", "1"}});
    FAIL("unknown key accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("unknown parameter 'wieght'") != std::string::npos);
    CHECK(std::string(e.what()).find("weight, mode, n") != std::string::npos);
  }
  CHECK_THROWS_AS(Params("s", specs, {{"weight", "abc"}}), InputError);
  CHECK_THROWS_AS(Params("s", specs, {{"mode", "median"}}), InputError);
  CHECK_THROWS_AS(Params("s", specs, {{"n", "1.5"}}), InputError);
}

TEST_CASE("params: strategy specs and pipelines parse") {
  auto s = StrategySpec::parse("laplacian:weight=10,stay=0.1");
  CHECK(s.name == "laplacian");
  CHECK(s.params.at("weight") == "10");
  CHECK(s.params.at("stay") == "0.1");
  CHECK_THROWS_AS(StrategySpec::parse("laplacian:weight"), InputError);
  auto p = PipelineSpec::parse("ratio+crossing+laplacian:weight=3");
  CHECK(p.correspondence.name == "ratio");
  REQUIRE(p.filters.size() == 1);
  CHECK(p.filters[0].name == "crossing");
  CHECK(p.deformation.params.at("weight") == "3");
  CHECK(PipelineSpec::parse("ratio+laplacian").filters.empty());
  CHECK_THROWS_AS(PipelineSpec::parse("ratio"), InputError);
}

TEST_CASE("registry: built-ins are there; unknown and duplicate names are errors") {
  Registry r;
  register_builtin_plugins(r);
  CHECK(r.correspondence.find("ratio"));
  CHECK(r.filter.find("crossing"));
  CHECK(r.deformation.find("laplacian"));
  try {
    r.correspondence.get("nope");
    FAIL("unknown strategy accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("valid: ratio") != std::string::npos);
  }
  CHECK_THROWS_AS(r.filter.add(*r.filter.find("crossing")), InputError);
  CHECK_THROWS_AS(r.deformation.create(StrategySpec::parse("laplacian:bogus=1")), InputError);
}

TEST_CASE("point index: exact radius search in world units, nearest with a cut-off") {
  Points P(5, 3);
  P << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 3, 0, 0.5, 0.5, 0;
  PointIndex idx(P);
  std::vector<int> ids;
  std::vector<double> d;
  idx.radius(Vec3(0, 0, 0), 1.01, ids, d);
  REQUIRE(ids.size() == 3);  // 0, 0.5-0.5 (0.707), 1
  CHECK(ids[0] == 0);
  CHECK(ids[1] == 4);
  CHECK(d[1] == doctest::Approx(std::sqrt(0.5)));
  CHECK(ids[2] == 1);
  double dist = 0;
  CHECK(idx.nearest(Vec3(2.1, 0, 0), 0.2, &dist) == 2);
  CHECK(dist == doctest::Approx(0.1));
  CHECK(idx.nearest(Vec3(10, 0, 0), 1.0) == -1);
}

TEST_CASE("mesh: positions, rest positions, normals and per-vertex properties") {
  Mesh m = test::grid(3, 3);
  CHECK(m.n_vertices() == 9);
  CHECK(m.n_faces() == 8);
  CHECK(m.normal(4).z() == doctest::Approx(1.0));
  CHECK(m.mean_edge_length() > 1.0);
  Points p = m.positions();
  p.col(2).array() += 2.0;
  m.set_positions(p);
  CHECK(m.position(4).z() == 2.0);
  CHECK(m.rest(4).z() == 0.0);
  m.set_constraint(4, Vec3(1, 2, 3), 0.5);
  m.set_base_id(4, 7);
  Mesh copy = m;  // properties survive a copy
  CHECK(copy.constraint_weight(4) == 0.5);
  CHECK(copy.base_id(4) == 7);
  CHECK(copy.rest(4).z() == 0.0);
  copy.clear_constraints();
  CHECK(std::isnan(copy.constraint_target(4).x()));
}

TEST_CASE("mesh: the low-pass is N rounds of going halfway to the one-ring mean, in fewer steps") {
  const Mesh m = test::grid(40, 30);
  Points d(m.n_vertices(), 3);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int v = 0; v < d.rows(); ++v) d.row(v) << noise(rng), noise(rng), 10.0 + noise(rng);
  for (double edges : {1.0, 3.0, 10.0}) {
    CAPTURE(edges);
    const LowPass lp(m, edges);
    // The rounds as written, one at a time.
    Points x = d;
    for (int r = 0; r < lp.rounds(); ++r) {
      Points y = x;
      for (auto vh : m.openmesh().vertices()) {
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        int k = 0;
        for (auto nb : m.openmesh().vv_range(vh)) mean += x.row(nb.idx()), ++k;
        y.row(vh.idx()) = 0.5 * x.row(vh.idx()) + 0.5 * mean / k;
      }
      x = y;
    }
    CHECK(lp.rounds() == static_cast<int>(std::lround(2 * edges * edges)));
    CHECK((lp.apply(d) - x).cwiseAbs().maxCoeff() < 1e-6);
    if (edges == 10.0) CHECK(lp.terms() < lp.rounds() / 3);  // 200 rounds in about 55 steps
    // A constant stays, to rounding.
    const Points c = Points::Constant(d.rows(), 3, 2.5);
    CHECK((lp.apply(c) - c).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("base points: missing ones are skipped with a warning; too few or collinear ones are errors") {
  BasePoints b;
  b.ref_vertex = {0, 1, 2, 3};
  b.ref_anchor.resize(4, 3);
  b.ref_anchor << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
  b.target = b.ref_anchor;
  b.target(3, 0) = NAN;
  std::vector<std::string> w;
  b.validate("a.txt", "b.txt", &w);
  CHECK(w.size() == 1);
  CHECK(b.usable_ids().size() == 3);
  b.target(2, 1) = NAN;
  CHECK_THROWS_WITH_AS(b.validate("a.txt", "b.txt", nullptr), doctest::Contains("at least 3"), InputError);
  b.target << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0;  // on one line
  CHECK_THROWS_WITH_AS(b.validate("a.txt", "b.txt", nullptr), doctest::Contains("collinear"), InputError);
  b.target.resize(3, 3);
  CHECK_THROWS_WITH_AS(b.validate("a.txt", "b.txt", nullptr), doctest::Contains("counts differ"), InputError);
}

TEST_CASE("io: meshes, clouds and base-point files in the documented formats") {
  const std::string d = test::temp_dir();
  test::write_file(d + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  Mesh F = read_mesh(d + "/tri.obj");
  CHECK(F.n_vertices() == 4);
  test::write_file(d + "/bad.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  CHECK_THROWS_AS(read_mesh(d + "/bad.obj"), InputError);
  test::write_file(d + "/nofaces.obj", "v 0 0 0\nv 1 0 0\n");
  CHECK_THROWS_WITH_AS(read_mesh(d + "/nofaces.obj"), doctest::Contains("no triangles"), InputError);
  CHECK_THROWS_WITH_AS(read_mesh(d + "/missing.obj"), doctest::Contains("missing.obj"), InputError);
  // Binary PLY, either byte order, with a property after the face list: the list walk that
  // refuses a lying count (test_hostile) reads a well-formed file through.
  for (const bool big : {false, true}) {
    std::string ply = std::string("ply\nformat binary_") + (big ? "big" : "little") +
                      "_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n";
    auto put = [&](auto v) {
      char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      if (big) std::reverse(b, b + sizeof v);
      ply.append(b, sizeof v);
    };
    for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 1.f, 1.f, 0.f}) put(c);
    for (const std::array<int32_t, 3>& f : {std::array<int32_t, 3>{0, 1, 2}, {1, 3, 2}}) {
      put(uint8_t{3});
      for (int32_t i : f) put(i);
      put(uint8_t{0});
    }
    test::write_file(d + "/tri.ply", ply);
    const Mesh P = read_mesh(d + "/tri.ply");
    CHECK(P.n_faces() == 2);
    CHECK(P.position(3).isApprox(Eigen::Vector3d(1, 1, 0)));
  }

  test::write_file(d + "/c.xyz", "# comment\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n");
  Target T = read_target(d + "/c.xyz");
  CHECK(T.size() == 4);
  CHECK(std::abs(T.normals(0, 2)) == doctest::Approx(1.0));
  CHECK(T.normals(0, 2) < 0);  // oriented toward the sensor at the origin
  test::write_file(d + "/c.ply",
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                   "property float nx\nproperty float ny\nproperty float nz\nend_header\n0 0 0 0 0 2\n1 2 3 1 0 0\n");
  Target P = read_target(d + "/c.ply");
  CHECK(P.size() == 2);
  CHECK(P.points(1, 2) == 3.0f);
  CHECK(P.normals(0, 2) == 1.0);  // normalised

  BasePoints b;
  test::write_file(d + "/ref.txt", "# i name vertex x y z\n0 a 0 0 0 0\n1 b 1 1 0 0\n");
  read_reference_base(d + "/ref.txt", F, b);
  CHECK(b.ref_vertex == std::vector<int>{0, 1});
  CHECK(b.names[1] == "b");
  test::write_file(d + "/ref2.txt", "3\n0 1 0\n0.3 0.3 0.5\n");
  read_reference_base(d + "/ref2.txt", F, b);
  CHECK(b.ref_vertex == std::vector<int>{3, 2, -1});  // id, snapped position, free anchor
  test::write_file(d + "/ref3.txt", "9\n");
  CHECK_THROWS_WITH_AS(read_reference_base(d + "/ref3.txt", F, b), doctest::Contains("not a vertex"), InputError);
  test::write_file(d + "/tgt.txt", "0 a 0 1 1 2 3\n1 b 1 0 1 2 3\n2 c 2 1 nan nan nan\n");
  read_target_base(d + "/tgt.txt", b);
  CHECK(b.target(0, 2) == 3.0);
  CHECK(std::isnan(b.target(1, 0)));  // not visible = missing
  CHECK(std::isnan(b.target(2, 0)));
}

TEST_CASE("io: outputs are all-or-nothing") {
  const std::string d = test::temp_dir();
  Mesh m = test::grid(2, 2);
  {
    OutputBatch batch;
    batch.mesh(d + "/R.obj", m, m.positions());
    batch.text(d + "/R.txt", "hello");
  }  // never committed
  CHECK_FALSE(test::exists(d + "/R.obj"));
  CHECK_FALSE(test::exists(d + "/.tmp-R.obj"));
  OutputBatch batch;
  batch.mesh(d + "/sub/R.obj", m, m.positions());
  batch.commit();
  CHECK(read_mesh(d + "/sub/R.obj").n_vertices() == 4);
  CHECK_THROWS_AS(batch.mesh(d + "/R.xyz", m, m.positions()), InputError);
}

TEST_CASE("scheduler: step rules and the report per iteration") {
  CHECK(step_fraction("linear", 2, 4) == 0.5);
  CHECK(step_fraction("full", 1, 4) == 1.0);
  CHECK(step_fraction("slides", 4, 4) == 0.0);
  CHECK_THROWS_AS(step_fraction("fast", 1, 2), InputError);
  CHECK(format_ranges({0, 1, 8, 9, 10, 31}) == "0-1, 8-10, 31");
  CHECK(format_ranges({}) == "none");
}
