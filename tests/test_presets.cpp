// Named presets as a user meets them: `mimic list` says what each expands to, `--pipeline NAME`
// runs exactly that, and an option given beside a preset wins over the preset's.
#include <doctest/doctest.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "helpers.hpp"
#include "mimic/fit/presets.hpp"

using mimic::test::contains;
using mimic::test::read_file;
using mimic::test::run_mimic;

namespace {

// `mimic list presets` parsed: name -> the options it expands to, as printed after '='.
std::map<std::string, std::string> listed_presets() {
  const auto r = run_mimic("list presets");
  REQUIRE(r.code == 0);
  std::map<std::string, std::string> out;
  std::istringstream in(r.out);
  std::string line, name;
  while (std::getline(in, line)) {
    if (line.rfind("      = ", 0) == 0) {
      REQUIRE_FALSE(name.empty());
      out[name] = line.substr(8);
    } else if (line.rfind("  ", 0) == 0 && line[2] != ' ') {
      name = line.substr(2, line.find(' ', 2) - 2);
    }
  }
  return out;
}

// A transfer of the grid case with D from the schedule (a preset may set it), not GridCase's --radius.
std::string transfer(const mimic::test::GridCase& c, const std::string& extra) {
  return "-q transfer -r " + c.ref + " -t " + c.cloud + " --base-ref " + c.bref + " --base-target " + c.btgt + " -o " +
         c.out + " " + extra;
}

// Its report's pipeline and schedule, and the neutral fit's pipeline with two fits.
nlohmann::json report_of(const mimic::test::GridCase& c, const std::string& extra) {
  const auto r = run_mimic(transfer(c, extra));
  CAPTURE(extra);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  nlohmann::json j = nlohmann::json::parse(read_file(c.dir + "/out/R.report.json"));
  nlohmann::json out = {{"pipeline", j["pipeline"]}, {"schedule", j["schedule"]}};
  if (j.contains("neutral_fit")) out["neutral_pipeline"] = j["neutral_fit"]["pipeline"];
  return out;
}

// The grid case's cloud as its own neutral view too: two fits.
std::string two_fits(const mimic::test::GridCase& c) {
  return " --target-neutral " + c.cloud + " --base-target-neutral " + c.btgt;
}

// `expansion` without `option` and its value, if it has them.
std::string without(std::string expansion, const std::string& option) {
  const auto at = expansion.find(" " + option + " ");
  if (at == std::string::npos) return expansion;
  const auto end = expansion.find(' ', at + option.size() + 2);
  return expansion.erase(at, end == std::string::npos ? std::string::npos : end - at);
}

}  // namespace

TEST_CASE("presets: each runs exactly what 'mimic list' says it expands to") {
  const auto listed = listed_presets();
  // Every preset of the table is listed, the seed and the defaults among them.
  CHECK(listed.size() == mimic::presets().size());
  for (const char* name : {"seed", "default", "two-fits", "video"}) CHECK(listed.count(name) == 1);
  CHECK(contains(listed.at("seed"), "--pipeline ratio+crossing+laplacian --iterations 6 --radius-edges 1.5 --relax 2"));
  const mimic::test::GridCase c;
  for (const auto& [name, expansion] : listed) {
    CAPTURE(name);
    const nlohmann::json by_name = report_of(c, "--pipeline " + name);
    const std::string R = read_file(c.dir + "/out/R.ply");
    // The grid's target is a cloud: a preset's --depth-smooth applies to depth images only, and
    // given by hand it is refused there ("presets: a preset's depth smoothing" checks it on one);
    // --neutral-deform applies to two fits only, refused in one.
    const std::string one_fit = without(without(expansion, "--depth-smooth"), "--neutral-deform");
    CHECK(by_name == report_of(c, one_fit));
    CHECK(R == read_file(c.dir + "/out/R.ply"));
    const nlohmann::json two = report_of(c, "--pipeline " + name + two_fits(c));
    CHECK(two == report_of(c, without(expansion, "--depth-smooth") + two_fits(c)));
  }
  // Without a pipeline a transfer runs the preset `default`.
  const nlohmann::json plain = report_of(c, "");
  CHECK(plain == report_of(c, std::string("--pipeline ") + mimic::kDefaultPreset));
  CHECK(plain["pipeline"] == mimic::PipelineSpec::parse(mimic::find_preset(mimic::kDefaultPreset)->pipeline).str());
  CHECK(plain["schedule"]["guard_once"] == true);
}

TEST_CASE("presets: an option given beside a preset wins over the preset's, and an unknown name lists them") {
  const mimic::test::GridCase c;
  const nlohmann::json two = report_of(c, "--pipeline two-fits");
  CHECK(two["schedule"]["pull"] == "plane");
  CHECK(report_of(c, "--pipeline two-fits --pull point")["schedule"]["pull"] == "point");
  CHECK(report_of(c, "--pull point --pipeline two-fits")["schedule"]["pull"] == "point");  // in any order
  const nlohmann::json seed = report_of(c, "--pipeline seed -k 3 --deform arap");
  CHECK(seed["schedule"]["iterations"] == 3);
  CHECK(seed["pipeline"] == "ratio+crossing+arap");  // a part given on its own replaces the preset's
  CHECK(report_of(c, "--pipeline seed --filter none")["pipeline"] == "ratio+laplacian");
  // two-fits fits R0 by ARAP with a hundred times the depth's weight of R1; a --deform deforms both fits, and
  // --neutral-deform the neutral one alone.
  const std::string expression = "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03";
  const nlohmann::json both = report_of(c, "--pipeline two-fits" + two_fits(c));
  CHECK(both["pipeline"] == expression);
  CHECK(both["neutral_pipeline"] == "closest:direction=mesh+distance+normal_angle+arap:base_weight=10,iterations=1,scale=global,weight=3");
  const nlohmann::json arap = report_of(c, "--pipeline two-fits --deform arap" + two_fits(c));
  CHECK(arap["pipeline"] == "closest:direction=mesh+distance+normal_angle+arap");
  CHECK(arap["neutral_pipeline"] == arap["pipeline"]);
  const nlohmann::json r0 = report_of(c, "--pipeline two-fits --neutral-deform arap:weight=2" + two_fits(c));
  CHECK(r0["pipeline"] == expression);
  CHECK(r0["neutral_pipeline"] == "closest:direction=mesh+distance+normal_angle+arap:weight=2");
  std::remove(c.out.c_str());
  mimic::test::expect_error(transfer(c, "--neutral-deform arap"), "--neutral-deform needs --target-neutral", c.out);
  mimic::test::expect_error(transfer(c, "--neutral-deform arap:wieght=3" + two_fits(c)), "arap: unknown parameter 'wieght'", c.out);
  std::remove(c.out.c_str());
  mimic::test::expect_error(transfer(c, "--pipeline sead"), "pipeline 'sead' is no preset (seed, default, two-fits, video)",
                            c.out);
}

TEST_CASE("presets: bench runs a preset with its schedule and says so in each row") {
  const std::string faces = mimic::test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string out = mimic::test::temp_dir() + "/bench";
  const auto r = run_mimic("-q bench --cases " + faces + "/c01_jaw_open_A-id0_B-id1 --targets clean -p two-fits -k 2 -o " + out);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(read_file(out + ".json"));
  const nlohmann::json& row = j["rows"][1];
  CHECK(row["pipeline"] == "two-fits");
  CHECK(row["pipeline_spec"] == mimic::find_preset("two-fits")->pipeline);
  CHECK(row["settings"]["pull"] == "plane");   // the preset's
  CHECK(row["settings"]["iterations"] == 2);   // the bench's own option wins
  CHECK(j["settings"]["pull"] == "auto");      // what the bench itself was given
  // The transfer's repair, as the child reported it (docs/two-fits.md, "Contacts, then the guard").
  CHECK(row["repair"]["untangled"].get<int>() >= 0);
  CHECK(row["repair"]["held_back"].get<int>() >= 0);
}

TEST_CASE("presets: a preset's depth smoothing applies to a depth image, and --depth-smooth given wins") {
  const std::string faces = mimic::test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string C = faces + "/c01_jaw_open_A-id0_B-id1/", dir = mimic::test::temp_dir(), out = dir + "/R.obj";
  const std::string run = "-q transfer -r " + C + "A_neutral.obj -t " + C + "B_expr_depth.png --camera " + C +
                          "camera.json --base-ref " + C + "A_landmarks.txt --base-target " + C + "B_landmarks.txt -o " + out;
  auto smoothing = [&](const std::string& extra) {
    const auto r = run_mimic(run + " " + extra);
    CAPTURE(extra);
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    return nlohmann::json::parse(read_file(dir + "/R.report.json"))["inputs"]["depth_smooth_pixels"];
  };
  const auto listed = listed_presets();
  CHECK(contains(listed.at("default"), "--depth-smooth 2"));
  CHECK(smoothing("") == 2);  // the preset default, as listed
  const std::string R = read_file(out);
  CHECK(smoothing(listed.at("default")) == 2);  // its expansion runs the same
  CHECK(R == read_file(out));
  CHECK(smoothing("--depth-smooth 0") == 0);  // given, it wins
  CHECK(R != read_file(out));
  CHECK(smoothing("--pipeline seed") == 0);  // the seed reads the pixels as they are
}
