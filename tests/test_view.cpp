// `mimic view`: the page opened in a real browser (headless Chromium, software WebGL) with the
// network cut off. The page keeps its state as JSON in <pre id="status">, which --dump-dom
// prints once the page has run for a while of virtual time; what needs real time (how fast a
// sequence plays) is read by viewer/bench.mjs, which drives Chromium from node.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "helpers.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"

using namespace mimic;
namespace fs = std::filesystem;

namespace {

const std::string kChromium = "/usr/bin/chromium";

// Chromium on `page` for `budget_ms` of virtual time, no host reachable: the page's status, and
// a screenshot at `png` when given.
nlohmann::json page_status(const std::string& page, int budget_ms, const std::string& png = "") {
  const std::string flags = "--headless --no-sandbox --disable-gpu --window-size=1000,700 --host-resolver-rules='MAP * ~NOTFOUND' "
                            "--virtual-time-budget=" + std::to_string(budget_ms) + " ";
  const std::string url = "file://" + fs::absolute(page).string();
  if (!png.empty()) std::system((kChromium + " " + flags + "--screenshot=" + png + " " + url + " >/dev/null 2>&1").c_str());
  FILE* p = popen((kChromium + " " + flags + "--dump-dom " + url + " 2>/dev/null").c_str(), "r");
  std::string dom;
  char buf[65536];
  for (size_t n; p && (n = fread(buf, 1, sizeof buf, p)) > 0;) dom.append(buf, n);
  if (p) pclose(p);
  const std::string open = "<pre id=\"status\">";
  const auto a = dom.find(open), b = dom.find("</pre>", a);
  if (a == std::string::npos || b == std::string::npos || b == a + open.size()) return {};
  return nlohmann::json::parse(dom.substr(a + open.size(), b - a - open.size()), nullptr, false);
}

// viewer/bench.mjs on `page` for `seconds` of real time: its exit code and its output (one JSON
// line; on a failure, its message).
test::RunResult run_bench(const std::string& page, int seconds) {
  const std::string cmd = "node --experimental-websocket " + std::string(MIMIC_SOURCE_DIR) + "/viewer/bench.mjs " + page +
                          " " + std::to_string(seconds) + " 2>&1";
  test::RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  for (size_t n; p && (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = p ? pclose(p) : -1;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Screenshots go beside the test binary's working folder, for a person to look at.
std::string screenshot(const std::string& name) {
  fs::create_directories("screenshots");
  return (fs::current_path() / "screenshots" / name).string();
}

}  // namespace

TEST_CASE("view: a still result's page draws the face and scales the error bar to the error") {
  MIMIC_REQUIRE_SHARED(kChromium);
  const std::string dir = test::temp_dir();
  const Mesh F = test::grid(20, 20, 0.01);
  Points R = F.positions(), G = F.positions();
  for (int v = 0; v < R.rows(); ++v) R(v, 2) += 0.002 * (1 + std::sin(10 * G(v, 0)));  // 0 to 4 mm off the truth
  OutputBatch b;
  b.mesh(dir + "/F.obj", F, F.positions());
  b.mesh(dir + "/R.obj", F, R);
  b.mesh(dir + "/G.obj", F, G);
  b.commit();
  const auto r = test::run_mimic("view " + dir + "/R.obj -r " + dir + "/F.obj --truth " + dir + "/G.obj -o " + dir + "/v.html");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto s = page_status(dir + "/v.html", 2000, screenshot("view_still.png"));
  CAPTURE(s.dump());
  REQUIRE(s.is_object());
  CHECK(s["nonblank"] == true);
  CHECK(s["frames"] == 1);
  CHECK(s["mode"] == "error");
  // The errors reach 4 mm: the scale's top is the next round figure above their 98th percentile.
  CHECK(s["bar_top_mm"] == 5);
}

TEST_CASE("view: a sequence's page plays: the frame counter advances at the glb's rate") {
  MIMIC_REQUIRE_SHARED(kChromium);
  const std::string dir = test::temp_dir();
  const Mesh F = test::grid(20, 20, 0.01);
  const Points P = F.positions();
  constexpr int kFrames = 40;
  {
    GlbAnimationWriter glb(dir + "/A.glb", F, 10.0);
    OutputBatch b;
    for (int k = 0; k < kFrames; ++k) {
      Points X = P;
      X.col(2).array() += 0.003 * std::sin(0.3 * k);
      glb.add_frame(X);
      char name[32];
      std::snprintf(name, sizeof name, "/truth_%04d.obj", k);
      X.col(2).array() += 0.001;  // the truth 1 mm away from the result everywhere
      b.mesh(dir + name, F, X);
    }
    glb.write(b);
    b.commit();
  }
  const auto r = test::run_mimic("view " + dir + "/A.glb --truth '" + dir + "/truth_%04d.obj' -o " + dir + "/v.html");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto s = page_status(dir + "/v.html", 2000, screenshot("view_sequence.png"));
  CAPTURE(s.dump());
  REQUIRE(s.is_object());
  CHECK(s["frames"] == kFrames);
  CHECK(s["playing"] == true);
  CHECK(s["nonblank"] == true);
  CHECK(s["bar_top_mm"] == 1);
  // The rate, in real time against a clock the page does not keep: viewer/bench.mjs reads the
  // page's frame counter twice, 3 s apart on node's clock, through the DevTools protocol. (Under
  // --virtual-time-budget the page's frame timestamps do not follow Chromium's virtual clock.)
  MIMIC_REQUIRE_SHARED(std::string("/usr/bin/node"));
  const auto b = run_bench(dir + "/v.html", 3);
  // This node has no WebSocket (3), or is too old for the flag that turns it on (9, "bad option"):
  // it cannot drive Chromium.
  if (b.code == 3 || (b.code == 9 && test::contains(b.out, "bad option"))) {
    MESSAGE(MIMIC_SKIP_MARK " " << b.out);
    return;
  }
  CAPTURE(b.out);
  REQUIRE(b.code == 0);
  const auto j = nlohmann::json::parse(b.out, nullptr, false);
  REQUIRE(j.is_object());
  const double wall = j["wall_seconds"].get<double>(), stepped = j["stepped"].get<double>();
  CHECK(wall > 2.5);
  // 10 frames/s: the counter moves on whole frames, and each read sees the page's last drawn
  // frame, which a loaded machine may draw late: 2 frames and 15% either way.
  CHECK(std::abs(stepped - 10.0 * wall) <= 2.0 + 0.15 * 10.0 * wall);
}

// The frames drawn per second in real time (viewer/bench.mjs, Chromium driven by node) for a page
// the size of the shared video's: A's 90 true frames at 30 frames/s, shown beside themselves as
// the truth (3 meshes of 18k triangles). Printed, never checked: it follows the machine's load.
TEST_CASE("view: a 90-frame face sequence's page: how fast it draws (printed, not checked)") {
  MIMIC_REQUIRE_SHARED(kChromium);
  MIMIC_REQUIRE_SHARED(std::string("/usr/bin/node"));
  const std::string S = test::shared_path("data/sequences/s01_talk_A-id0_B-id1");
  MIMIC_REQUIRE_SHARED(S);
  const std::string dir = test::temp_dir();
  const Mesh F = read_mesh(S + "/A_neutral.obj");
  {
    GlbAnimationWriter glb(dir + "/A.glb", F, 30.0);
    for (int k = 0; k < 90; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "/groundtruth/A_expr_%04d.ply", k);
      glb.add_frame(read_points(S + name));
    }
    OutputBatch b;
    glb.write(b);
    b.commit();
  }
  const auto r = test::run_mimic("view " + dir + "/A.glb --truth '" + S + "/groundtruth/A_expr_%04d.ply' -o " + dir + "/v.html");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  CHECK(fs::file_size(dir + "/v.html") < 20'000'000u);
  const std::string out = run_bench(dir + "/v.html", 4).out;
  MESSAGE("the 90-frame page, " << fs::file_size(dir + "/v.html") / 1e6 << " MB, playing in headless Chromium for 4 s: " << out);
}

TEST_CASE("view: bad input gives one message naming the file, and writes nothing") {
  const std::string dir = test::temp_dir();
  const Mesh F = test::grid(5, 5, 0.01);
  const Mesh F2 = test::grid(6, 5, 0.01);
  OutputBatch b;
  b.mesh(dir + "/F.obj", F, F.positions());
  b.mesh(dir + "/F2.obj", F2, F2.positions());
  b.commit();
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"view " + dir + "/F.obj -o " + dir + "/v.html", "--reference"},
           {"view " + dir + "/F2.obj -r " + dir + "/F.obj -o " + dir + "/v.html", "F2.obj"},
           {"view " + dir + "/none.glb -o " + dir + "/v.html", "none.glb"},
           {"view " + dir + "/F.obj -r " + dir + "/F.obj --truth " + dir + "/F2.obj -o " + dir + "/v.html", "F2.obj"}}) {
    CAPTURE(args);
    const auto r = test::run_mimic(args);
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(test::contains(r.out, needle));
    CHECK(!fs::exists(dir + "/v.html"));
  }
}

TEST_CASE("view: a still result without --reference finds F in the R.report.json beside it") {
  const test::GridCase c;
  REQUIRE(test::run_mimic(c.args()).code == 0);  // R.ply and R.report.json, which names F
  const std::string page = c.dir + "/v.html";
  auto r = test::run_mimic("view " + c.out + " -o " + page);
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(fs::exists(page));
  // With no report, or one naming an F that is gone, the message says which and asks for -r.
  fs::remove(page);
  fs::copy_file(c.out, c.dir + "/lone.ply");
  r = test::run_mimic("view " + c.dir + "/lone.ply -o " + page);
  CHECK(r.code == 2);
  CHECK(test::contains(r.out, c.dir + "/lone.ply: a still result needs --reference F (no lone.report.json beside it names F)"));
  fs::remove(c.ref);
  r = test::run_mimic("view " + c.out + " -o " + page);
  CHECK(r.code == 2);
  CHECK(test::contains(r.out, "R.report.json: names F as " + c.ref + ", which is not there: a still result needs --reference F"));
  r = test::run_mimic("view " + c.dir + "/none.obj -o " + page);
  CHECK(r.code == 2);
  CHECK(test::contains(r.out, c.dir + "/none.obj: missing"));
  CHECK(!fs::exists(page));
}

TEST_CASE("view: --truth's pattern: its folder is taken as written, and only the file name's %0Nd is expanded") {
  const std::string dir = test::temp_dir();
  const Mesh F = test::grid(5, 5, 0.01);
  {
    GlbAnimationWriter glb(dir + "/A.glb", F, 10.0);
    OutputBatch b;
    for (int k = 0; k < 3; ++k) {
      glb.add_frame(F.positions());
      for (const char* folder : {"/take%s", "/My%20take"}) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%04d.obj", k);
        b.mesh(dir + folder + name, F, F.positions());
      }
    }
    glb.write(b);
    b.commit();
  }
  for (const char* pattern : {"/take%s/frame_%04d.obj", "/My%20take/frame_%04d.obj"}) {
    const auto r = test::run_mimic("view " + dir + "/A.glb --truth '" + dir + pattern + "' -o " + dir + "/v.html");
    CAPTURE(r.out);
    CHECK(r.code == 0);
    CHECK(test::contains(r.out, "3 frames, with the truth"));
  }
  // A '%' in a file name that is not its one %0Nd: refused, naming it (printf read memory here).
  const auto r = test::run_mimic("view " + dir + "/A.glb --truth '" + dir + "/f_%s_d.obj' -o " + dir + "/v2.html");
  CHECK(r.code == 2);
  CHECK(test::contains(r.out, dir + "/f_%s_d.obj: the file name 'f_%s_d.obj' has a '%' that is not %d or %0Nd"));
  CHECK(!fs::exists(dir + "/v2.html"));
}

TEST_CASE("picture: -o x.png writes the same picture as the SVG, as a PNG at twice its size") {
  const std::string dir = test::temp_dir();
  const Mesh F = test::grid(20, 20, 0.01);
  Points R = F.positions();
  R.col(2).array() += 0.004;
  OutputBatch b;
  b.mesh(dir + "/F.obj", F, F.positions());
  b.mesh(dir + "/R.obj", F, R);
  b.commit();
  const std::string args = "-q picture --truth " + dir + "/F.obj " + dir + "/R.obj -o " + dir + "/pic.";
  REQUIRE(test::run_mimic(args + "svg").code == 0);
  const auto r = test::run_mimic(args + "png");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const std::string png = test::read_file(dir + "/pic.png"), svg = test::read_file(dir + "/pic.svg");
  REQUIRE(png.size() > 24);
  CHECK(png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) | (uint32_t(uint8_t(png[at + 2])) << 8) |
           uint8_t(png[at + 3]);
  };
  auto attribute = [&](const std::string& name) {  // the <svg> element's width or height
    const auto at = svg.find(name + "='", svg.find("<svg"));
    return std::stod(svg.substr(at + name.size() + 2));
  };
  CHECK(be32(16) == static_cast<uint32_t>(std::ceil(2 * attribute("width"))));
  CHECK(be32(20) == static_cast<uint32_t>(std::ceil(2 * attribute("height"))));
  // A drawn picture, not a blank page: a white PNG of that size compresses to about 3 kB.
  CHECK(png.size() > 8000);
}

TEST_CASE("view: the bundled example's and a shared face case's pages show their shapes") {
  MIMIC_REQUIRE_SHARED(kChromium);
  const std::string dir = test::temp_dir(), heart = std::string(MIMIC_SOURCE_DIR) + "/assets/heart";
  // The bundled example, as scripts/example.sh runs it, with its target points drawn over it.
  auto r = test::run_mimic("-q transfer --reference " + heart + "/circle.obj --target " + heart + "/heart.ply --base-ref " +
                           heart + "/base_circle.txt --base-target " + heart + "/base_heart.txt --radius 0.25 -o " + dir +
                           "/R.obj");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  r = test::run_mimic("view " + dir + "/R.obj -r " + heart + "/circle.obj --points " + heart + "/heart.ply -o " + dir + "/heart.html");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  auto s = page_status(dir + "/heart.html", 1500, screenshot("view_heart.png"));
  CAPTURE(s.dump());
  REQUIRE(s.is_object());
  CHECK(s["nonblank"] == true);
  CHECK(s["mode"] == "displacement");  // no truth: coloured by how far R moved from F
  // A shared face case: A's neutral face against A's truth of the expression.
  const std::string c = test::shared_faces() + "/c01_jaw_open_A-id0_B-id1";
  MIMIC_REQUIRE_SHARED(c);
  r = test::run_mimic("view " + c + "/A_neutral.obj -r " + c + "/A_neutral.obj --truth " + c + "/A_expr_groundtruth.obj -o " +
                      dir + "/face.html");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  s = page_status(dir + "/face.html", 1500, screenshot("view_face.png"));
  CAPTURE(s.dump());
  REQUIRE(s.is_object());
  CHECK(s["nonblank"] == true);
  CHECK(s["mode"] == "error");
  CHECK(s["bar_top_mm"].get<double>() >= 10);  // the jaw drops by 2-3 cm
}
