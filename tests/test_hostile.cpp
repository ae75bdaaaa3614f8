// Hostile input: files whose headers claim more than mimic reads (README, "Limits") are refused
// with one message naming the file, exit 2 and no output, before anything is allocated; and
// every fuzz seed and kept finding (tests/regress/<target>/) replays through its fuzz target.
#include <doctest/doctest.h>
#include <png.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "mimic/io.hpp"
#include "targets.hpp"

using mimic::test::contains;
using mimic::test::expect_error;
using mimic::test::write_file;

namespace {

using Case = mimic::test::GridCase;

// The PNG signature and IHDR of a 16-bit grayscale w x h image, and nothing after: a header that lies.
void write_png_header(const std::string& path, png_uint_32 w, png_uint_32 h) {
  FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  REQUIRE(info);
  if (setjmp(png_jmpbuf(png))) FAIL("libpng could not write " << path);
  png_init_io(png, f);
  png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_set_IHDR(png, info, w, h, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

const std::string kPly = "ply\nformat ascii 1.0\nelement vertex 1099511627776\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n";

}  // namespace

TEST_CASE("hostile: a PLY header claiming 2^40 vertices is refused, as target and as reference") {
  const Case c;
  const std::string ply = c.dir + "/huge.ply";
  write_file(ply, kPly);
  expect_error(c.args("-t " + ply), ply + ": the header claims 1099511627776 'vertex' elements; mimic reads at most 50000000",
               c.out);
  write_file(ply, kPly + "element face 1\nproperty list uchar int vertex_indices\n");  // a mesh: OpenMesh's reader
  expect_error(c.args("-r " + ply), ply + ": the header claims 1099511627776", c.out);
}

TEST_CASE("hostile: a binary PLY claiming more vertices than its bytes hold is refused as truncated") {
  const Case c;
  const std::string ply = c.dir + "/short.ply";
  write_file(ply, "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty double x\n"
                  "property double y\nproperty double z\nend_header\n0123456789");
  expect_error(c.args("-t " + ply), ply + ": the header claims 1000000 'vertex' elements, more than the", c.out);
}

TEST_CASE("hostile: OFF and OM headers claiming absurd counts are refused before OpenMesh reserves them") {
  const Case c;
  const std::string off = c.dir + "/huge.off";
  write_file(off, "OFF\n1000000000000 1 0\n0 0 0\n");
  expect_error(c.args("-r " + off), off + ": the header claims 1000000000000 vertices; mimic reads at most", c.out);
  write_file(off, "OFF\n40000000 40000000 0\n0 0 0\n");  // under the limits, not in 20 bytes
  expect_error(c.args("-r " + off), off + ": the header claims 40000000 vertices, more than the", c.out);
  // OpenMesh takes the two words after OFF as the counts, whatever they are: fuzz_mesh found
  // that a comment there made it reserve 2e9 vertices (tests/regress/mesh/off_comment_before_counts).
  write_file(off, "OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  expect_error(c.args("-r " + off), off + ": the OFF header has no vertex and face counts after 'OFF' (a comment there is not supported)", c.out);
  const std::string om = c.dir + "/huge.om";
  // "OM", triangles, version 2, then 4e9 vertices, 1 face and 3 edges, little-endian.
  write_file(om, std::string("OMT\x02\x00\x28\x6b\xee\x01\x00\x00\x00\x03\x00\x00\x00", 16));
  expect_error(c.args("-r " + om), om + ": the header claims 4000000000 vertices", c.out);
}

TEST_CASE("hostile: a depth PNG header of 100000 x 100000 is refused with the limit") {
  const Case c;
  const std::string png = c.dir + "/huge.png", cam = c.dir + "/camera.json";
  write_png_header(png, 100000, 100000);
  write_file(cam, R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480, "depth_scale": 0.001})");
  expect_error(c.args("-t " + png + " --camera " + cam),
               png + ": the image is 100000x100000; mimic reads depth images of at most 16384 pixels a side and "
                     "67108864 pixels",
               c.out);
  write_png_header(png, 9000, 9000);  // each side allowed, the product not
  expect_error(c.args("-t " + png + " --camera " + cam), png + ": the image is 9000x9000", c.out);
}

TEST_CASE("hostile: a base-point file of more rows than the limit is refused") {
  const Case c;
  const std::string many = c.dir + "/many.txt";
  {
    std::ofstream out(many);
    for (long i = 0; i <= mimic::kMaxBasePoints; ++i) out << "1 2 3\n";
  }
  expect_error(c.args("--base-target " + many), many + ": more than 100000 base points; mimic reads at most that many",
               c.out);
}

TEST_CASE("hostile: an OBJ or XYZ larger than 4 GiB is refused before it is read (a sparse file)") {
  const Case c;
  for (const std::string name : {"/huge.obj", "/huge.xyz"}) {
    const std::string path = c.dir + name;
    write_file(path, "v 0 0 0\n");
    std::filesystem::resize_file(path, (5LL << 30));  // sparse: no disk is used
    expect_error(c.args((name == "/huge.obj" ? "-r " : "-t ") + path),
                 path + ": the file is 5120 MiB; mimic reads at most 4096 MiB", c.out);
    std::filesystem::remove(path);
  }
}

TEST_CASE("hostile: a PLY element line without a count, and a negative count, are refused") {
  const Case c;
  const std::string ply = c.dir + "/bad.ply";
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex many\nproperty float x\nend_header\n");
  expect_error(c.args("-t " + ply), ply + ": PLY header line 'element vertex many' is not 'element <name> <count>'",
               c.out);
  write_file(ply, "ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nend_header\n");
  expect_error(c.args("-t " + ply), ply + ": the header claims a negative number of 'vertex' elements", c.out);
}

TEST_CASE("hostile: an OBJ vertex or face line that is not numbers is refused, naming the line") {
  // OpenMesh's OBJ reader, the fallback, aborts on such faces (tests/regress/mesh/obj_garbage_vertex).
  const Case c;
  const std::string obj = c.dir + "/garbage.obj";
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 zz\nf 1 2 3\n");
  expect_error(c.args("-r " + obj), obj + ": line 3: a vertex needs three numbers 'v x y z'", c.out);
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2\n");
  expect_error(c.args("-r " + obj), obj + ": line 5: a face needs at least 3 vertices", c.out);
}

TEST_CASE("hostile: a NaN strategy parameter and an integer out of int's range are refused") {
  const Case c;
  expect_error(c.args("--deform laplacian:weight=nan"), "parameter 'weight' must be a number, got 'nan'", c.out);
  expect_error(c.args("--deform arap:iterations=1e300"), "parameter 'iterations' must be an integer, got '1e300'", c.out);
}

// Each seed in fuzz/corpus/<target>/ and each kept finding in tests/regress/<target>/ through its
// fuzz target's function: refused with InputError or read, never anything else (the sanitized
// suite, scripts/test.sh --sanitize, also sees memory errors and undefined behaviour).
TEST_CASE("hostile: every fuzz seed and kept finding replays without a failure") {
  using Target = void (*)(const uint8_t*, size_t);
  const std::vector<std::pair<std::string, Target>> targets = {
      {"mesh", mimic::fuzz::mesh},   {"cloud", mimic::fuzz::cloud},         {"depth", mimic::fuzz::depth},
      {"camera", mimic::fuzz::camera}, {"base_points", mimic::fuzz::base_points}, {"spec", mimic::fuzz::spec}};
  int replayed = 0;
  for (const auto& [name, run] : targets)
    for (const char* root : {"/fuzz/corpus/", "/tests/regress/"}) {
      const std::filesystem::path dir = std::string(MIMIC_SOURCE_DIR) + root + name;
      if (!std::filesystem::is_directory(dir)) continue;
      for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        CAPTURE(entry.path().string());
        const std::string bytes = mimic::test::read_file(entry.path().string());
        CHECK_NOTHROW(run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
        ++replayed;
      }
    }
  CHECK(replayed >= 20);  // the seeds at least: a moved folder must not make this pass empty
}

namespace {
// Starts `mimic args` (split on spaces, no shell, so the signal reaches mimic itself), waits
// until a file named ".tmp-*" appears in `dir` (an output being written) or mimic ends, then
// kills it with SIGKILL. Returns whether it was still running when killed.
bool kill_while_writing(const std::string& args, const std::string& dir) {
  std::vector<std::string> words{MIMIC_EXE};
  std::istringstream ss(args);
  for (std::string w; ss >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().filename().string().rfind(".tmp-", 0) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return WIFSIGNALED(status);
      }
    usleep(50);
  }
  return false;
}
}  // namespace

TEST_CASE("hostile: a transfer killed with SIGKILL while writing leaves each output old or whole") {
  const Case c;
  REQUIRE(mimic::test::run_mimic(c.args()).code == 0);
  const std::string stem = c.dir + "/out/R";
  const std::string old_mesh = mimic::test::read_file(c.out), old_report = mimic::test::read_file(stem + ".report.json");
  int killed = 0;
  for (int run = 0; run < 8; ++run) {
    CAPTURE(run);
    // Another answer than the old files' (fewer iterations), so old and new can be told apart.
    killed += kill_while_writing(c.args("--iterations 3"), c.dir + "/out");
    const std::string mesh = mimic::test::read_file(c.out), report = mimic::test::read_file(stem + ".report.json");
    if (mesh != old_mesh) CHECK(mimic::read_mesh(c.out).n_vertices() == 100);  // the new R, whole
    if (report != old_report) CHECK(nlohmann::json::accept(report));
    // A killed run leaves its unfinished files under their .tmp- names; the next run replaces them.
    std::vector<std::filesystem::path> unfinished;
    for (const auto& e : std::filesystem::directory_iterator(c.dir + "/out"))
      if (e.path().filename().string().rfind(".tmp-", 0) == 0) unfinished.push_back(e.path());
    for (const auto& p : unfinished) std::filesystem::remove(p);
  }
  CHECK(killed > 0);  // the kill did land while files were being written
}
