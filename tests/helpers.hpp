#pragma once
// Small builders shared by the tests.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "mimic/mesh.hpp"

namespace mimic::test {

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
