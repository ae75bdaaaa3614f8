// The `mimic` program as a user meets it: outputs and what the report says, `list`, `--help`,
// and errors on bad input or options that cannot apply (message and exit code 2, nothing written).
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "helpers.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/fit/presets.hpp"
#include "mimic/io/output_batch.hpp"

using mimic::test::exists;
using mimic::test::run_mimic;
using mimic::test::write_file;
using mimic::test::contains;
using mimic::test::read_file;

namespace {

using CliCase = mimic::test::GridCase;
using mimic::test::expect_error;

}  // namespace

TEST_CASE("cli: transfer on any mesh and cloud writes all four outputs") {
  CliCase c;
  const auto r = run_mimic(c.args("--filter none -k 6"));
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const std::string stem = c.dir + "/out/R";
  CHECK(exists(stem + ".ply"));
  CHECK(exists(stem + ".correspondence.csv"));
  CHECK(exists(stem + ".displacement.csv"));
  auto report = nlohmann::json::parse(mimic::test::read_file(stem + ".report.json"));
  // The base points' warm start is iteration 0 of the report, with its times and held-back count.
  REQUIRE(report["iterations"].size() == 7);
  CHECK(report["iterations"][0]["k"] == 0);
  CHECK(report["iterations"][0]["ms"]["deform"].get<double>() > 0);
  CHECK(report["iterations"][0].contains("held_back"));
  // The totals' phases are the sums over every iteration, the warm start included.
  for (const char* phase : {"search", "filter", "deform", "guard", "measure"}) {
    double sum = 0;
    for (const auto& it : report["iterations"]) sum += it["ms"][phase].get<double>();
    CAPTURE(phase);
    CHECK(report["totals"]["ms"][phase].get<double>() == doctest::Approx(sum).epsilon(1e-12));
  }
  // What depends on F alone (the deformation's precompute, F's own intersections) is a phase too.
  CHECK(report["totals"]["ms"]["precompute"].get<double>() > 0);
  const auto& last = report["iterations"].back();
  CHECK(last["pairs_kept"].get<int>() > 50);
  CHECK(last.contains("unmatched"));
  CHECK(last["ms"].contains("deform"));
  // --pull auto pulls a cloud's pairs to its points; the report says which pull ran.
  CHECK(report["schedule"]["pull"] == "point");
  // The RMS is reporting only: measured when asked for, at the end (--rms) or at every iteration.
  CHECK(report["iterations"][1]["rms"].is_null());
  CHECK(report["totals"]["final_rms"].is_null());
  REQUIRE(run_mimic(c.args("--filter none -k 6 --rms")).code == 0);
  report = nlohmann::json::parse(mimic::test::read_file(stem + ".report.json"));
  CHECK(report["iterations"][1]["rms"].is_null());
  CHECK(report["totals"]["final_rms"].get<double>() > 0);
  REQUIRE(run_mimic(c.args("--filter none -k 6 --rms-every-iteration")).code == 0);
  report = nlohmann::json::parse(mimic::test::read_file(stem + ".report.json"));
  CHECK(report["totals"]["final_rms"].get<double>() < report["iterations"][1]["rms"].get<double>());
  const std::string disp = mimic::test::read_file(stem + ".displacement.csv");
  CHECK(std::count(disp.begin(), disp.end(), '\n') == 101);  // header + one row per vertex
}

TEST_CASE("cli: progress is one line per iteration on stderr, listing unmatched points") {
  CliCase c;
  const std::string a = c.args("-k 6");
  const auto r = run_mimic(a.substr(3));  // without -q
  CHECK(r.code == 0);
  for (int k = 1; k <= 6; ++k) CHECK(r.out.find("iteration " + std::to_string(k) + "/6") != std::string::npos);
  CHECK(r.out.find("no correspondence:") != std::string::npos);
}

TEST_CASE("cli: --quiet, --verbose and --threads may also come after the subcommand") {
  CliCase c;
  const std::string a = c.args().substr(3);  // without the leading -q
  auto r = run_mimic(a + " --quiet --threads 1");
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK_FALSE(contains(r.out, "iteration"));  // quiet: no progress at all
  r = run_mimic(a + " -q --verbose --threads=2");
  CHECK(r.code == 0);
  CHECK(run_mimic("list deformation --verbose").code == 0);
  std::remove(c.out.c_str());
  expect_error(a + " --threads -1", "--threads: must not be negative (got -1)", c.out);
}

TEST_CASE("cli: list shows the seed strategies with parameters; --help works everywhere") {
  auto r = run_mimic("list");
  CHECK(r.code == 0);
  for (const char* s : {"ratio", "crossing", "laplacian", "weight (float, default 1)", "max_error"})
    CHECK(r.out.find(s) != std::string::npos);
  for (const char* cmd : {"--help", "transfer --help", "list --help"}) {
    r = run_mimic(cmd);
    CHECK(r.code == 0);
    CHECK(r.out.find("Usage") != std::string::npos);
  }
  r = run_mimic("frobnicate");
  CHECK(r.code == 2);
}

TEST_CASE("cli: --version prints the project's version") {
  const auto r = run_mimic("--version");
  CHECK(r.code == 0);
  CHECK(r.out == std::string("mimic ") + MIMIC_VERSION + "\n");
}

TEST_CASE("cli: help shows the defaults that run: the preset's values, and which preset sets them") {
  // A help line's option and its shown default, as CLI11 prints them: "--relax FLOAT:POSITIVE=5".
  auto shown = [](const std::string& help, const std::string& option) {
    auto at = help.find("  " + option + " ");  // where its line starts, not a mention in another's help
    if (at == std::string::npos) at = help.find("," + option + " ");
    if (at == std::string::npos) return std::string("(absent)");
    ++at;
    const auto line = help.substr(at, help.find('\n', at) - at);
    const auto eq = line.find('=');
    const auto end = line.find(' ', eq);
    return eq == std::string::npos || eq > line.find("  ") ? std::string() : line.substr(eq + 1, end - eq - 1);
  };
  for (const auto& [command, preset] : std::vector<std::pair<std::string, const char*>>{
           {"transfer", mimic::kDefaultPreset}, {"bench", mimic::kDefaultPreset}, {"sequence", mimic::kSequencePreset}}) {
    CAPTURE(command);
    const auto r = run_mimic(command + " --help");
    REQUIRE(r.code == 0);
    for (const auto& [option, value] : mimic::preset_options(*mimic::find_preset(preset))) {
      if (option == "--pipeline" || option == "--guard-once" || option == "--neutral-deform") continue;
      CAPTURE(option);
      CHECK(shown(r.out, option) == value);
      CHECK(contains(r.out, "preset '" + std::string(preset) + "' sets " + value));
    }
  }
  // The ones issue 25 found showing the command's own defaults, not the one fit's.
  const std::string help = run_mimic("transfer --help").out;
  CHECK(shown(help, "--iterations") == "5");
  CHECK(shown(help, "--radius-edges") == "3");
  CHECK(shown(help, "--relax") == "5");
  CHECK(shown(help, "--step") == "full");
  CHECK(shown(help, "--depth-smooth") == "2");
  CHECK(contains(help, "with --target-neutral, preset 'two-fits' sets 3"));
  CHECK(contains(help, "preset 'default' turns it on"));  // --guard-once
}

TEST_CASE("cli: a misspelt command or option is named, with the nearest valid one") {
  const CliCase c;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"transfr", "'transfr' is not a mimic command; did you mean 'transfer'?"},
           {c.args("--base-reference " + c.bref), "--base-reference is not an option of 'mimic transfer'; did you mean --base-ref?"},
           {c.args("--tagret " + c.cloud), "--tagret is not an option of 'mimic transfer'; did you mean --target?"},
           {c.args("--iters 3"), "--iters is not an option of 'mimic transfer'; did you mean --iterations?"},
           {"-q sequence --frame-iters 2", "--frame-iters is not an option of 'mimic sequence'; did you mean --frame-iterations?"},
           {"--thread 2 list", "--thread is not an option of 'mimic'; did you mean --threads?"},
           {c.args("--zzzzzzzz"), "--zzzzzzzz is not an option of 'mimic transfer'"}}) {
    CAPTURE(args);
    const auto r = run_mimic(args);
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.rfind("mimic: " + message, 0) == 0);
    CHECK(!contains(r.out, "is required"));
    CHECK(!contains(r.out, "not expected"));
    CHECK_FALSE(exists(c.out));
  }
  CHECK(!contains(run_mimic(c.args("--zzzzzzzz")).out, "did you mean"));  // nothing near: no guess
}

TEST_CASE("cli: transfer refuses an -o it cannot write before the fit, not after it") {
  const CliCase c;
  write_file(c.dir + "/file", "a file\n");
  for (const auto& [out, message] : std::vector<std::pair<std::string, std::string>>{
           {c.dir + "/file/R.obj", "cannot be written: " + c.dir + "/file is a file, not a folder"},
           {c.dir + "/file/deeper/R.obj", "cannot be written: " + c.dir + "/file is a file, not a folder"},
           {c.dir + "/R.xyz", "unsupported output mesh format '.xyz'"},
           {c.dir, "is a folder"}}) {
    CAPTURE(out);
    // Without -q: a fit would print its iterations first.
    const auto r = run_mimic(c.args().substr(3) + " -o " + out);
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, out + ": -o: " + message));
    CHECK(!contains(r.out, "iteration"));
    CHECK(!contains(r.out, "F: "));
  }
  const auto r = run_mimic(c.args("--svg " + c.dir + "/file"));
  CHECK(r.code == 2);
  CHECK(contains(r.out, c.dir + "/file: --svg: exists and is not a folder"));
}

TEST_CASE("cli: bad input gives one clear message naming the problem, exit 2, no output") {
  CliCase c;
  expect_error(c.args("-r " + c.dir + "/nope.obj"), "nope.obj: cannot open", c.out);
  expect_error(c.args("--corr telepathy"), "unknown correspondence strategy 'telepathy' (valid: ratio", c.out);
  expect_error(c.args("--deform laplacian:wieght=3"), "unknown parameter 'wieght'", c.out);
  expect_error(c.args("--filter crossing:margin=abc"), "must be a number", c.out);
  write_file(c.dir + "/two.txt", "11\n18\n");
  write_file(c.dir + "/two_t.txt", "1.1 1 0.945\n8.1 1 0.945\n");
  expect_error(c.args("--base-ref " + c.dir + "/two.txt --base-target " + c.dir + "/two_t.txt"), "at least 3", c.out);
  write_file(c.dir + "/three_t.txt", "1.1 1 0.945\n8.1 1 0.945\n1.1 8 0.945\n");
  expect_error(c.args("--base-target " + c.dir + "/three_t.txt"), "counts differ", c.out);
  write_file(c.dir + "/nan_t.txt", "1.1 1 nan\n8.1 1 nan\n1.1 8 0.945\n8.1 8 0.945\n");
  expect_error(c.args("--base-target " + c.dir + "/nan_t.txt"), "only 2 usable base points", c.out);
  write_file(c.dir + "/broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  expect_error(c.args("-r " + c.dir + "/broken.obj"), "broken.obj", c.out);
  expect_error(c.args("-o " + c.dir + "/R.xyz"), "unsupported output mesh format", c.dir + "/R.xyz");
  expect_error(c.args("--iterations 0"), "iterations", c.out);
  expect_error(c.args("--base-rings -1"), "--base-rings: must not be negative (got -1)", c.out);
}

TEST_CASE("cli: picture draws one panel per result and refuses a different topology") {
  const CliCase c;
  REQUIRE(run_mimic(c.args()).code == 0);
  const std::string svg = c.dir + "/cmp.svg";
  const auto ok = run_mimic("picture --truth " + c.ref + " --reference " + c.ref + " " + c.out + " " + c.out +
                            " --title first --title second -o " + svg);
  CAPTURE(ok.out);
  CHECK(ok.code == 0);
  const std::string s = read_file(svg);
  CHECK(contains(s, "<svg"));
  CHECK(contains(s, ">first<"));
  CHECK(contains(s, ">second<"));
  CHECK(contains(s, "truth: how far it moved"));
  CHECK(contains(s, "<polygon"));
  CHECK(contains(ok.out, "wrote " + svg));
  // -q: the picture, and not a word.
  const auto quiet = run_mimic("-q picture --truth " + c.ref + " " + c.out + " -o " + c.dir + "/quiet.svg");
  CHECK(quiet.code == 0);
  CHECK(quiet.out.empty());
  CHECK(exists(c.dir + "/quiet.svg"));

  write_file(c.dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string bad = c.dir + "/bad.svg";
  const auto r = run_mimic("picture --truth " + c.ref + " " + c.dir + "/tri.obj -o " + bad);
  CHECK(r.code == 2);
  CHECK(contains(r.out, "tri.obj"));
  CHECK_FALSE(exists(bad));
  const auto t = run_mimic("picture --truth " + c.ref + " " + c.out + " --title a --title b -o " + bad);
  CHECK(t.code == 2);
  CHECK(contains(t.out, "--title"));
  CHECK_FALSE(exists(bad));
}

TEST_CASE("cli: --align-points that pick fewer than 3 base points are an error naming the file") {
  const CliCase c;
  const auto r = run_mimic(c.args("--align-points 'nose*'"));
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, c.bref));
  CHECK(contains(r.out, "--align-points"));
  CHECK_FALSE(exists(c.out));
  CHECK(run_mimic(c.args("--align-points 0,1,2,3")).code == 0);
}

TEST_CASE("cli: options that cannot apply are errors naming the option and why, exit 2, no output") {
  const CliCase c;
  // Each belongs to the two-fit mode, so without --target-neutral it would change nothing.
  for (const std::string& opt : std::vector<std::string>{"--transfer displacement", "--neutral-icp 10", "--no-track",
                                                         "--untangle-rounds 0", "--base-target-neutral " + c.btgt,
                                                         "--camera-neutral " + c.dir + "/camera.json"}) {
    const std::string name = opt.substr(0, opt.find(' '));
    expect_error(c.args(opt), name + " needs --target-neutral: ", c.out);
  }
  expect_error(c.args("--align none --icp 5"), "--icp refines the alignment of T to F, and --align none asks for none",
               c.out);
  CHECK(run_mimic(c.args("--icp 5")).code == 0);  // with an alignment to refine it applies
}

TEST_CASE("cli: --radius-edges beside --radius, --guard-rings without the guard, --align-points without an "
          "alignment, and a depth image's options with a cloud, are errors, exit 2") {
  const CliCase c;
  // D is --radius or --radius-edges mean edges, never both (the grid case gives --radius).
  expect_error(c.args("--radius-edges 2"), "--radius-edges: D is given by --radius, so --radius-edges cannot apply",
               c.out);
  expect_error(c.args("--no-guard --guard-rings 1"),
               "--guard-rings: says how far the guard holds back, and --no-guard switches it off", c.out);
  expect_error(c.args("--align none --align-points all"),
               "--align-points picks the base points the alignment uses, and --align none asks for none", c.out);
  // The depth image's options, with a cloud.
  for (const std::string& opt : std::vector<std::string>{"--camera " + c.dir + "/camera.json", "--stride 2",
                                                         "--depth-min 0.1", "--depth-max 2", "--roi 0 0 5 5", "--depth-smooth 3"}) {
    const std::string name = opt.substr(0, opt.find(' '));
    expect_error(c.args(opt), name + " applies to a depth image (.png), and " + c.cloud + " is not one", c.out);
  }
}

TEST_CASE("cli: eval and bench refuse options that cannot apply, naming them and why, exit 2, no output") {
  const CliCase c;
  const std::string json = c.dir + "/eval.json";
  const std::string eval = "-q eval --result " + c.ref + " --truth " + c.ref + " --json " + json + " ";
  REQUIRE(run_mimic(eval).code == 0);
  std::remove(json.c_str());
  // How to read and align T, without a T.
  for (const std::string& opt : std::vector<std::string>{"--base-ref " + c.bref, "--base-target " + c.btgt,
                                                         "--align none", "--align-points all"}) {
    const std::string name = opt.substr(0, opt.find(' '));
    expect_error(eval + opt, name + " reads or aligns the target for the fit RMS, and there is no --target", json);
  }
  expect_error(eval + "--stride 2", "--stride applies to a depth image (.png), and there is no --target", json);
  // A still-case bench's options with --sequences, and a video bench's with --cases.
  const std::string out = c.dir + "/bench";
  for (const std::string& opt : std::vector<std::string>{"-p closest+laplacian", "--targets clean", "--transfer fit",
                                                         "--align none", "--pull plane", "--no-guard", "-k 3"}) {
    CAPTURE(opt);
    expect_error("-q bench --sequences " + c.dir + " -o " + out + " " + opt,
                 " applies to still cases (--cases), not to --sequences", out + ".json");
  }
  // -o and --keep serve both kinds: here the run gets as far as finding no video in the folder.
  expect_error("-q bench --sequences " + c.dir + " -o " + out + " --keep " + c.dir + "/kept", "holds no sequence folders",
               out + ".json");
  expect_error("-q bench --cases " + c.dir + " -o " + out + " --align none --align-points all",
               "--align-points picks the base points the alignment uses, and --align none asks for none", out + ".json");
  for (const std::string& opt : std::vector<std::string>{"--bases clean", "--depth clean", "--repeat 2",
                                                         "--sequence-args x"}) {
    const std::string name = opt.substr(0, opt.find(' '));
    expect_error("-q bench --cases " + c.dir + " -o " + out + " " + opt,
                 name + " applies to --sequences, not to still cases (--cases)", out + ".json");
  }
}

TEST_CASE("cli: with --icp the report's base-point residual is the one of the transform it reports") {
  // The grid case's base points say T sits 0.28 below F, its surface says 0.3 above: ICP moves
  // T onto F, away from the base points' fit, by 0.58.
  const CliCase c;
  auto alignment = [&](const std::string& extra) {
    const auto r = run_mimic(c.args(extra));
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    return nlohmann::json::parse(read_file(c.dir + "/out/R.report.json"))["alignment"];
  };
  const auto plain = alignment(""), icp = alignment("--icp 10");
  REQUIRE(contains(icp["method"].get<std::string>(), "+icp"));
  CHECK(plain["rms_after"].get<double>() < 1e-6);
  // The residual recomputed from the files and the reported transform: S(base target) - base ref.
  const mimic::Points F = mimic::read_mesh(c.ref).positions();
  std::istringstream targets(read_file(c.btgt));
  double sq = 0;
  int n = 0;
  for (const int v : {11, 18, 81, 88}) {
    mimic::Vec3 q;
    targets >> q.x() >> q.y() >> q.z();
    mimic::Vec3 s;
    for (int i = 0; i < 3; ++i) {
      s[i] = icp["translation"][i].get<double>();
      for (int j = 0; j < 3; ++j) s[i] += icp["scale"].get<double>() * icp["rotation"][i][j].get<double>() * q[j];
    }
    sq += (s - F.row(v).transpose()).squaredNorm(), ++n;
  }
  CHECK(icp["rms_after"].get<double>() == doctest::Approx(std::sqrt(sq / n)).epsilon(1e-9));
  CHECK(icp["rms_after"].get<double>() == doctest::Approx(0.58).epsilon(0.01));
}

namespace {
// A report without its times ("ms" objects and frames/s), the one thing a rerun may change.
nlohmann::json without_times(nlohmann::json j) {
  if (j.is_object()) {
    // Times are under "ms" or "ms_<what>" (sequence.json's neutral_fit.ms_parts), and frames/s.
    for (auto it = j.begin(); it != j.end();)
      it = it.key() == "ms" || it.key().rfind("ms_", 0) == 0 ? j.erase(it) : std::next(it);
    j.erase("frames_per_second");
    for (auto& [key, value] : j.items()) value = without_times(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = without_times(value);
  }
  return j;
}

// Runs `mimic -q <threads> args -o <dir>/<i>/<out>` for each thread setting and checks that
// every run wrote the same bytes as the first: `files` byte for byte, `reports` as JSON
// without their times.
void check_same_outputs(const std::string& args, const std::string& out, const std::vector<std::string>& files,
                        const std::vector<std::string>& reports) {
  const std::string dir = mimic::test::temp_dir();
  // 1 against 2 threads, and 2 twice: OpenMP's schedule differs from run to run.
  const std::vector<std::string> runs = {"--threads 1", "--threads 2", "--threads 2"};
  for (size_t i = 0; i < runs.size(); ++i) {
    const auto r = run_mimic("-q " + runs[i] + " " + args + " -o " + dir + "/" + std::to_string(i) + "/" + out);
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
  }
  for (size_t i = 1; i < runs.size(); ++i) {
    CAPTURE(runs[i]);
    const std::string a = dir + "/0/", b = dir + "/" + std::to_string(i) + "/";
    for (const auto& f : files) {
      CAPTURE(f);
      REQUIRE(mimic::test::exists(a + f));
      CHECK(read_file(a + f) == read_file(b + f));
    }
    for (const auto& f : reports) {
      CAPTURE(f);
      CHECK(without_times(nlohmann::json::parse(read_file(a + f))) ==
            without_times(nlohmann::json::parse(read_file(b + f))));
    }
  }
}
}  // namespace

TEST_CASE("cli: the same answer at any thread count and on every run, byte for byte (one fit and two fits on shared "
          "c01)") {
  const std::string faces = mimic::test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + "/c01_jaw_open_A-id0_B-id1/";
  const std::string one = "transfer -r " + c + "A_neutral.obj -t " + c + "B_expr_depth.png --camera " + c +
                          "camera.json --base-ref " + c + "A_landmarks.txt --base-target " + c + "B_landmarks.txt";
  const std::vector<std::string> outputs = {"R.obj", "R.correspondence.csv", "R.displacement.csv"};
  SUBCASE("one fit") { check_same_outputs(one, "R.obj", outputs, {"R.report.json"}); }
  // Two fits cover both searches' threads, the neutral alignment's ICP, the transfer and its guard.
  SUBCASE("two fits") {
    std::vector<std::string> files = outputs;
    files.insert(files.end(), {"R.fit_neutral.obj", "R.fit_expression.obj"});
    check_same_outputs(one + " --target-neutral " + c + "B_neutral_depth.png --base-target-neutral " + c +
                           "B_landmarks_neutral.txt",
                       "R.obj", files, {"R.report.json"});
  }
}

TEST_CASE("cli: the same answer at any thread count at 148k vertices, where a factorisation runs its BLAS on two "
          "threads (shared c01, Loop-subdivided twice)") {
  const std::string faces = mimic::test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + "/c01_jaw_open_A-id0_B-id1/", dir = mimic::test::temp_dir();
  mimic::TriMesh m = mimic::read_mesh(c + "A_neutral.obj").openmesh();
  OpenMesh::Subdivider::Uniform::LoopT<mimic::TriMesh, double> loop;
  loop.attach(m);
  loop(2);
  loop.detach();
  REQUIRE(m.n_vertices() > 100000);  // past ShiftedCholesky's kBlasThreadsFrom rows
  REQUIRE(OpenMesh::IO::write_mesh(m, dir + "/A_neutral.obj", OpenMesh::IO::Options(), 10));
  check_same_outputs("transfer -r " + dir + "/A_neutral.obj -t " + c + "B_expr_depth.png --camera " + c +
                         "camera.json --base-ref " + c + "A_landmarks.txt --base-target " + c + "B_landmarks.txt",
                     "R.obj", {"R.obj"}, {"R.report.json"});
}

TEST_CASE("cli: a sequence gives the same A.glb and frames at any thread count and on every run (shared video, 12 "
          "frames)") {
  const std::string seqs = mimic::test::shared_path("data/sequences");
  MIMIC_REQUIRE_SHARED(seqs);
  // Frames 12-23, where the mouth starts to move (the first ten are at rest), with detector
  // base points: the rest search, the per-frame ICP, the fits and the low-pass all take part.
  check_same_outputs(mimic::test::shared_sequence_args(mimic::test::temp_dir(), 12, 12, "detector") + " --obj",
                     "", {"A.glb", "frame_0000.obj", "frame_0011.obj"}, {"sequence.json"});
}
