// Plugins from outside, as a user meets them: examples/plugin (built against the build tree by
// the plugin_example_build-tree fixture) loaded with --plugin or MIMIC_PLUGIN_PATH, seen in
// `mimic list`, used in a transfer; and each way loading can fail: one message naming the
// library, exit code 2, nothing written.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../helpers.hpp"
#include "mimic/plugin.hpp"

using mimic::test::exists;
using mimic::test::write_file;

namespace {

const std::string example = MIMIC_EXAMPLE_PLUGIN;

// Runs mimic with `args`; MIMIC_PLUGIN_PATH is unset unless `env` sets it ("VAR=value ...").
mimic::test::RunResult run(const std::string& args, const std::string& env = "") {
  mimic::test::RunResult r;
  const std::string cmd = "env -u MIMIC_PLUGIN_PATH " + env + " " + MIMIC_EXE + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool has(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

// A bumpy 10 x 10 grid and a cloud 0.3 above it, with normals (+z, as the grid's).
struct Case {
  std::string dir = mimic::test::temp_dir();
  std::string ref = dir + "/F.obj", cloud = dir + "/T.xyz", bref = dir + "/bref.txt", btgt = dir + "/btgt.txt",
              out = dir + "/out/R.ply";
  Case() {
    std::string obj, xyz;
    const int n = 10;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double z = 0.05 * ((x - 4.5) * (x - 4.5) + (y - 4.5) * (y - 4.5));
        obj += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
        xyz += std::to_string(x + 0.1) + " " + std::to_string(y) + " " + std::to_string(z + 0.3) + " 0 0 1\n";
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
  std::string transfer(const std::string& extra) const {
    return "-q transfer -r " + ref + " -t " + cloud + " --base-ref " + bref + " --base-target " + btgt + " -o " + out +
           " --radius 1.2 --filter none " + extra;
  }
};

// One clear message naming `needles`, exit code 2, and `out` (if given) not written.
void expect_error(const mimic::test::RunResult& r, std::initializer_list<std::string> needles,
                  const std::string& out = "") {
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(has(r.out, "mimic: error: "));
  for (const auto& n : needles) CHECK(has(r.out, n));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') <= 3);
  if (!out.empty()) CHECK_FALSE(exists(out));
}

}  // namespace

TEST_CASE("plugin: --plugin adds the example's strategy to mimic list, beside the built-in ones") {
  REQUIRE(exists(example));
  const auto r = run("--plugin " + example + " list correspondence");
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(has(r.out, "example_nearest"));
  CHECK(has(r.out, "max_angle (float, default 60)"));
  CHECK(has(r.out, "skip_border (bool, default false)"));
  CHECK(has(r.out, "ratio"));
  CHECK_FALSE(has(run("list correspondence").out, "example_nearest"));  // not without the plugin
}

TEST_CASE("plugin: a transfer runs with the plugin's correspondence strategy") {
  Case c;
  auto r = run("--plugin " + example + " " + c.transfer("--corr example_nearest:max_angle=45"));
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const std::string stem = c.dir + "/out/R";
  REQUIRE(exists(stem + ".ply"));
  const auto report = nlohmann::json::parse(mimic::test::read_file(stem + ".report.json"));
  CHECK(has(report.dump(), "example_nearest"));
  REQUIRE(report["iterations"].size() == 6);
  CHECK(report["iterations"].back()["pairs_kept"].get<int>() > 50);
  CHECK(report["totals"]["final_rms"].get<double>() < report["iterations"][0]["rms"].get<double>());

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
    CHECK(has(r.out, "example_nearest"));
    CHECK(has(r.out, "mimic: plugin example 1.0 ("));
    CHECK(has(r.out, "correspondence example_nearest"));
  }
  // A bare file name is the file in the current directory, not a search of the library path.
  const auto r = run("--plugin libmimic_example.so list correspondence", "--chdir=" + dir);
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(has(r.out, "example_nearest"));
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
  CHECK_FALSE(has(r.out, "the loader called"));
}

TEST_CASE("plugin: a strategy name registered twice is one error naming the library, exit 2") {
  Case c;
  expect_error(run("--plugin " + example + " --plugin " + example + " " + c.transfer("--corr example_nearest")),
               {example, "correspondence strategy 'example_nearest' is already registered"}, c.out);
  // MIMIC_PLUGIN_PATH loads first, then --plugin: the same library from both is a duplicate too.
  expect_error(run("--plugin " + example + " list", "MIMIC_PLUGIN_PATH=" + example),
               {example, "'example_nearest' is already registered"});
}
