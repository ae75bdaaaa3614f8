// Plugins from outside, as a user meets them: examples/plugin (built against the build tree by
// the plugin_example_build-tree fixture) loaded with --plugin or MIMIC_PLUGIN_PATH, seen in
// `mimic list`, used in a transfer; and each way loading can fail: one message naming the
// library, exit code 2, nothing written.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../helpers.hpp"
#include "mimic/strategy/plugin.hpp"

using mimic::test::exists;
using mimic::test::write_file;

namespace {

const std::string example = MIMIC_EXAMPLE_PLUGIN;

mimic::test::RunResult run(const std::string& args, const std::string& env = "") {
  return mimic::test::run_mimic(args, env);
}

using mimic::test::contains;

// The CLI tests' grid case, with +z normals on the cloud (as the grid's).
struct Case : mimic::test::GridCase {
  Case() : GridCase(true) {}
  std::string transfer(const std::string& extra) const { return args("--filter none " + extra); }
};

// One clear message naming `needles`, exit code 2, and `out` (if given) not written.
void expect_error(const mimic::test::RunResult& r, std::initializer_list<std::string> needles,
                  const std::string& out = "") {
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, "mimic: error: "));
  for (const auto& n : needles) CHECK(contains(r.out, n));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') <= 3);
  if (!out.empty()) CHECK_FALSE(exists(out));
}

}  // namespace

TEST_CASE("plugin: --plugin adds the example's strategy to mimic list, beside the built-in ones") {
  REQUIRE(exists(example));
  const auto r = run("--plugin " + example + " list correspondence");
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(contains(r.out, "example_nearest"));
  CHECK(contains(r.out, "max_angle (float, default 60)"));
  CHECK(contains(r.out, "skip_border (bool, default false)"));
  CHECK(contains(r.out, "ratio"));
  CHECK_FALSE(contains(run("list correspondence").out, "example_nearest"));  // not without the plugin
}

TEST_CASE("plugin: a transfer runs with the plugin's correspondence strategy") {
  Case c;
  auto r = run("--plugin " + example + " " + c.transfer("--corr example_nearest:max_angle=45 -k 6 --rms"));
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const std::string stem = c.dir + "/out/R";
  REQUIRE(exists(stem + ".ply"));
  const auto report = nlohmann::json::parse(mimic::test::read_file(stem + ".report.json"));
  CHECK(contains(report.dump(), "example_nearest"));
  REQUIRE(report["iterations"].size() == 7);  // the warm start (k = 0), then 1..6
  CHECK(report["iterations"].back()["pairs_kept"].get<int>() > 50);
  CHECK(report["totals"]["final_rms"].get<double>() > 0);

  // The plugin's own InputError (thrown in the plugin, caught by mimic) is a usage error.
  Case d;
  r = run("--plugin " + example + " " + d.transfer("--corr example_nearest:max_angle=400"));
  expect_error(r, {"example_nearest: max_angle must be in (0, 180] degrees"}, d.out);
  // The registry's parameter checking covers plugin strategies as well.
  r = run("--plugin " + example + " " + d.transfer("--corr example_nearest:max_angel=4"));
  expect_error(r, {"unknown parameter 'max_angel'"}, d.out);
}

TEST_CASE("plugin: MIMIC_PLUGIN_PATH takes files and directories, and --verbose says what was loaded") {
  namespace fs = std::filesystem;
  const std::string dir = mimic::test::temp_dir();
  fs::copy_file(example, dir + "/libmimic_example.so");
  write_file(dir + "/README.txt", "not a library, and not named *.so: skipped\n");
  for (const std::string& path : {example, dir, ":" + dir + ":", "/nonexistent-but-empty-entries-are-skipped::" + dir}) {
    CAPTURE(path);
    const auto r = run("-v list correspondence", "MIMIC_PLUGIN_PATH='" + path + "'");
    CAPTURE(r.out);
    if (path.rfind("/nonexistent", 0) == 0) {
      expect_error(r, {"MIMIC_PLUGIN_PATH", "/nonexistent-but-empty-entries-are-skipped", "no such file"});
      continue;
    }
    CHECK(r.code == 0);
    CHECK(contains(r.out, "example_nearest"));
    CHECK(contains(r.out, "mimic: plugin example 1.0 ("));
    CHECK(contains(r.out, "correspondence example_nearest"));
  }
  // A bare file name is the file in the current directory, not a search of the library path.
  const auto r = run("--plugin libmimic_example.so list correspondence", "--chdir=" + dir);
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(contains(r.out, "example_nearest"));
}

TEST_CASE("plugin: a library that is missing or not a plugin is one error naming it, exit 2") {
  Case c;
  const std::string missing = c.dir + "/nope.so";
  expect_error(run("--plugin " + missing + " " + c.transfer("")), {missing, "cannot load plugin: no such file"}, c.out);
  expect_error(run("--plugin " + c.dir + " list"), {c.dir, "is a directory"});

  write_file(c.dir + "/fake.so", "not an ELF file\n");
  expect_error(run("--plugin " + c.dir + "/fake.so list"), {c.dir + "/fake.so", "cannot load plugin: "});

  const std::string no_entry = MIMIC_TEST_NO_ENTRY;
  expect_error(run("--plugin " + no_entry + " " + c.transfer("")),
               {no_entry, "not a mimic plugin: it has no mimic_plugin_info() entry point"}, c.out);
  for (const char* libm : {"/lib/x86_64-linux-gnu/libm.so.6", "/usr/lib/x86_64-linux-gnu/libm.so.6"})
    if (exists(libm)) expect_error(run(std::string("--plugin ") + libm + " list"), {libm, "not a mimic plugin"});
  // Through MIMIC_PLUGIN_PATH as well.
  expect_error(run("list", "MIMIC_PLUGIN_PATH=" + no_entry), {no_entry, "not a mimic plugin"});
}

TEST_CASE("plugin: a plugin built for another ABI version is refused, not called") {
  const std::string wrong = MIMIC_TEST_WRONG_ABI;
  const auto r = run("--plugin " + wrong + " list");
  const std::string ours = std::to_string(MIMIC_PLUGIN_ABI_VERSION), theirs = std::to_string(MIMIC_PLUGIN_ABI_VERSION + 1);
  expect_error(r, {wrong, "plugin built for plugin ABI version " + theirs + ", this mimic speaks version " + ours,
                   "rebuild the plugin"});
  CHECK_FALSE(contains(r.out, "the loader called"));
}

TEST_CASE("plugin: a strategy name registered twice is one error naming the library, exit 2") {
  Case c;
  expect_error(run("--plugin " + example + " --plugin " + example + " " + c.transfer("--corr example_nearest")),
               {example, "correspondence strategy 'example_nearest' is already registered"}, c.out);
  // MIMIC_PLUGIN_PATH loads first, then --plugin: the same library from both is a duplicate too.
  expect_error(run("--plugin " + example + " list", "MIMIC_PLUGIN_PATH=" + example),
               {example, "'example_nearest' is already registered"});
}
