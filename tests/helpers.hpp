#pragma once
// Small builders shared by the tests.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "builtin.hpp"
#include "mimic/geometry/base_points.hpp"
#include "mimic/core/error.hpp"
#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"
#include "mimic/io/depth_image.hpp"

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

// A fresh folder under the system temp folder, removed with everything in it when the test
// program exits (a run made 74 of them, and left them all behind).
inline std::string temp_dir() {
  struct Made {
    std::vector<std::string> dirs;
    ~Made() {
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Made made;
  const std::string base = (std::filesystem::temp_directory_path() / "mimic-test-XXXXXX").string();
  std::vector<char> tmpl(base.begin(), base.end());
  tmpl.push_back('\0');
  const char* d = mkdtemp(tmpl.data());
  if (!d) FAIL("cannot make a folder at " << base);
  made.dirs.push_back(d);
  return d;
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
// Runs the mimic executable with `args` (a shell-quoted string). MIMIC_PLUGIN_PATH is unset
// unless `env` ("VAR=value ...") sets it, so a user's plugins cannot change a test.
inline RunResult run_mimic(const std::string& args, const std::string& env = "") {
  RunResult r;
  const std::string cmd = "env -u MIMIC_PLUGIN_PATH " + env + " " + std::string(MIMIC_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// `mimic args` fails as bad input should: exit 2, one short message holding `needle`, and no
// file at `out`.
inline void expect_error(const std::string& args, const std::string& needle, const std::string& out) {
  CAPTURE(args);
  const auto r = run_mimic(args);
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, needle));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') <= 3);  // one clear message, not a dump
  CHECK_FALSE(exists(out));
}

// The message of the InputError `f` throws; fails the check (and returns "") if it throws none.
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL_CHECK("no InputError thrown");
  return "";
}

// Files for a generic CLI run, not the bundled one: a bumpy 10 x 10 grid OBJ, a cloud 0.3
// above it shifted by 0.1 in x (with +z normals if `normals`), and four base points by vertex id.
struct GridCase {
  std::string dir = temp_dir();
  std::string ref = dir + "/F.obj", cloud = dir + "/T.xyz", bref = dir + "/bref.txt", btgt = dir + "/btgt.txt",
              out = dir + "/out/R.ply";
  explicit GridCase(bool normals = false) {
    std::string obj, xyz;
    const int n = 10;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double z = 0.05 * ((x - 4.5) * (x - 4.5) + (y - 4.5) * (y - 4.5));
        obj += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
        xyz += std::to_string(x + 0.1) + " " + std::to_string(y) + " " + std::to_string(z + 0.3) +
               (normals ? " 0 0 1\n" : "\n");
      }
    for (int y = 0; y + 1 < n; ++y)
      for (int x = 0; x + 1 < n; ++x) {
        const int a = y * n + x + 1, b = a + 1, c = a + n, d = c + 1;
        obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(d) + "\n";
        obj += "f " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c) + "\n";
      }
    write_file(ref, obj);
    write_file(cloud, xyz);
    write_file(bref, "11\n18\n81\n88\n");
    write_file(btgt, "1.1 1 0.945\n8.1 1 0.945\n1.1 8 0.945\n8.1 8 0.945\n");
  }
  // A quiet transfer of this case with `extra` options.
  std::string args(const std::string& extra = "") const {
    return "-q transfer -r " + ref + " -t " + cloud + " --base-ref " + bref + " --base-target " + btgt + " -o " + out +
           " --radius 1.2 " + extra;
  }
};

// `rel` under the shared data folder beside the checkout (../shared), whether or not it exists.
inline std::string shared_path(const std::string& rel) { return std::string(MIMIC_SHARED_DIR) + "/" + rel; }
// `mimic sequence --obj`'s mesh of frame `k` in the output folder `out`.
inline std::string frame_obj(const std::string& out, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%04d.obj", k);
  return out + name;
}

// The shared face cases; a test reading them starts with MIMIC_REQUIRE_SHARED(faces).
inline std::string shared_faces() { return shared_path("data/faces"); }

// A shared case's target base points (`dir`/B_landmarks<sfx>.txt, camera frame, visible or not)
// projected into its depth image by its camera.json: where a perfect detector puts them, #L by 2.
inline Eigen::MatrixX2d projected_base_points(const std::string& dir, const std::string& sfx = "") {
  const Camera cam = read_camera(dir + "/camera.json");
  std::ifstream in(dir + "/B_landmarks" + sfx + ".txt");
  std::vector<Eigen::Vector2d> px;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    int i, vertex, visible;
    std::string name;
    double x, y, z;
    s >> i >> name >> vertex >> visible >> x >> y >> z;
    px.emplace_back(cam.fx * x / z + cam.cx, cam.fy * y / z + cam.cy);
  }
  Eigen::MatrixX2d out(px.size(), 2);
  for (size_t l = 0; l < px.size(); ++l) out.row(l) = px[l].transpose();
  return out;
}

// `mimic sequence` options for `count` frames of a shared video from frame `first` on (noisy
// depth, `bases` base points: clean, noisy or detector, or detect: no base-point files, B's
// detected), read from list files written into `dir`; add -o. Check
// MIMIC_REQUIRE_SHARED(shared_path("data/sequences")) first.
inline std::string shared_sequence_args(const std::string& dir, int first, int count, const std::string& bases,
                                        const std::string& video = "s01_talk_A-id0_B-id1") {
  const std::string s = shared_path("data/sequences/" + video + "/");
  std::string frames, base;
  for (int k = first; k < first + count; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d", k);
    frames += s + "depth/noisy/" + name + ".png\n";
    base += s + "landmarks/" + bases + "/" + name + ".txt\n";
  }
  write_file(dir + "/frames.txt", frames);
  std::string args = "sequence -r " + s + "A_neutral.obj --base-ref " + s + "A_landmarks.txt --camera " + s +
                     "camera.json --frames " + dir + "/frames.txt";
  if (bases == "detect") return args;
  write_file(dir + "/bases.txt", base);
  return args + " --base-target " + dir + "/bases.txt";
}

}  // namespace mimic::test

// MIMIC_REQUIRE_SHARED(path): a test that needs shared data (../shared is not part of the
// checkout) begins with it, e.g.
//   const std::string seqs = mimic::test::shared_path("data/sequences");
//   MIMIC_REQUIRE_SHARED(seqs);
// Where `path` is absent it prints MIMIC_SKIP_MARK with the path and returns from the test.
// A skipped test must not count as passed, and doctest has no skip of its own, so
// tests/CMakeLists.txt defines the mark once and gives every CTest test the
// SKIP_REGULAR_EXPRESSION that matches it: CTest then reports the test as "Not Run (Skipped)".
#define MIMIC_REQUIRE_SHARED(path)                                           \
  do {                                                                       \
    const std::string mimic_required_ = (path);                              \
    if (!std::filesystem::exists(mimic_required_)) {                         \
      MESSAGE(MIMIC_SKIP_MARK " " << mimic_required_ << " is absent");       \
      return;                                                                \
    }                                                                        \
  } while (false)
