#pragma once
// Small builders shared by the tests.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "builtin.hpp"
#include "mimic/base_points.hpp"
#include "mimic/mesh.hpp"
#include "mimic/target.hpp"

namespace mimic::test {

// The built-in strategies, registered once for all tests.
inline Registry& registry() {
  static Registry r = [] {
    Registry x;
    register_builtin_plugins(x);
    return x;
  }();
  return r;
}

// A w x h grid in the z = 0 plane with spacing `step`, two triangles per cell.
inline Mesh grid(int w, int h, double step = 1.0) {
  TriMesh m;
  std::vector<TriMesh::VertexHandle> v;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v.push_back(m.add_vertex(TriMesh::Point(x * step, y * step, 0)));
  for (int y = 0; y + 1 < h; ++y)
    for (int x = 0; x + 1 < w; ++x) {
      const int a = y * w + x, b = a + 1, c = a + w, d = c + 1;
      m.add_face(v[a], v[b], v[d]);
      m.add_face(v[a], v[d], v[c]);
    }
  return Mesh(std::move(m));
}

// A small case with a known answer: F is a gently curved 12 x 12 grid (spacing 1), T is F's
// vertices moved by `offset` along z (normals of F), base points are 4 spread vertices.
struct SmallCase {
  Mesh F;
  Target T;
  BasePoints base;
};
inline SmallCase small_case(double offset = 0.0) {
  TriMesh m = grid(12, 12).openmesh();
  for (auto vh : m.vertices()) {
    auto& p = m.point(vh);
    p[2] = 0.02 * ((p[0] - 5.5) * (p[0] - 5.5) + (p[1] - 5.5) * (p[1] - 5.5));
  }
  SmallCase c{Mesh(std::move(m)), {}, {}};
  const Points P = c.F.positions();
  c.T.points = P;
  c.T.points.col(2).array() += offset;
  c.T.normals.resize(P.rows(), 3);
  for (int i = 0; i < P.rows(); ++i) c.T.normals.row(i) = c.F.normal(i).transpose();
  c.T.build_index();
  c.base.ref_vertex = {13, 22, 121, 130, 66};
  c.base.ref_anchor.resize(5, 3);
  c.base.target.resize(5, 3);
  for (int l = 0; l < 5; ++l) {
    c.base.ref_anchor.row(l) = P.row(c.base.ref_vertex[l]);
    c.base.target.row(l) = c.T.points.row(c.base.ref_vertex[l]);
  }
  return c;
}

inline std::string temp_dir() {
  char tmpl[] = "/tmp/mimic-test-XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

inline void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool exists(const std::string& path) { return std::ifstream(path).good(); }

struct RunResult {
  int code = -1;
  std::string out;  // stdout and stderr together
};
// Runs the mimic executable with `args` (a shell-quoted string).
inline RunResult run_mimic(const std::string& args) {
  RunResult r;
  const std::string cmd = std::string(MIMIC_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The shared face data, or "" where ../shared is absent (tests then say they skipped).
inline std::string shared_faces() {
  const std::string d = std::string(MIMIC_SHARED_DIR) + "/data/faces";
  return exists(d + "/README.md") ? d : "";
}

}  // namespace mimic::test
