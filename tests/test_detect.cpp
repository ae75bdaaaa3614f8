// Base points detected, not given: dlib68 on a shading of B's depth or on an image registered to
// it, in a transfer without --base-target.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <png.h>

#include "builtin.hpp"
#include "helpers.hpp"
#include "mimic/fit/job.hpp"
#include "png_writer.hpp"

using namespace mimic;
using namespace mimic::test;

namespace {

const std::string kCase = "/c01_jaw_open_A-id0_B-id1";

std::string transfer_args(const std::string& c, const std::string& out) {
  return "-q transfer -r " + c + "/A_neutral.obj -t " + c + "/B_expr_depth.png --camera " + c + "/camera.json --base-ref " +
         c + "/A_landmarks.txt -o " + out;
}

}  // namespace

TEST_CASE("detect: a shared case's 32 base points are found on the shading of its depth, within a few pixels") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase;
  auto detector = registry().detector.create(StrategySpec::parse("dlib68"));
  for (const std::string sfx : {"", "_noisy"}) {
    JobOptions job;
    job.reference = c + "/A_neutral.obj";
    job.target = c + "/B_expr_depth" + sfx + ".png";
    job.camera = c + "/camera.json";
    job.base_reference = c + "/A_landmarks.txt";
    job.depth.smooth = 2;
    const Inputs in = load_inputs(job, nullptr, detector.get());
    REQUIRE(in.detection);
    const Eigen::MatrixX2d truth = projected_base_points(c, sfx);
    std::vector<double> err;
    for (int l = 0; l < kBasePointCount; ++l)
      if (truth.row(l).allFinite() && in.detection->pixels.row(l).allFinite())
        err.push_back((truth.row(l) - in.detection->pixels.row(l)).norm());
    std::sort(err.begin(), err.end());
    REQUIRE(err.size() >= 28);
    const double median = err[err.size() / 2];
    MESSAGE("c01" << sfx << ": " << err.size() << " points, median " << median << " px, worst " << err.back() << " px");
    CHECK(median < 6.0);
    CHECK(in.base.usable_ids().size() >= 28);
  }
}

TEST_CASE("detect: a transfer without --base-target detects them, writes them back as a file, and that file gives them again") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir();
  const auto r = run_mimic(transfer_args(c, dir + "/R.obj"));
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto report = nlohmann::json::parse(read_file(dir + "/R.report.json"));
  REQUIRE(report.contains("base_points_detected"));
  CHECK(report["base_points_detected"]["on"] == "views of " + c + "/B_expr_depth.png");
  CHECK(report["base_points_detected"]["points"].size() == kBasePointCount);
  REQUIRE(exists(dir + "/R.base_target.txt"));
  // Given back, the file is read as pixel base points: the same fit, within a rounding of them.
  const auto again = run_mimic(transfer_args(c, dir + "/R2.obj") + " --base-target " + dir + "/R.base_target.txt");
  CAPTURE(again.out);
  REQUIRE(again.code == 0);
  const Mesh R = read_mesh(dir + "/R.obj"), R2 = read_mesh(dir + "/R2.obj");
  CHECK((R.positions() - R2.positions()).rowwise().norm().maxCoeff() < 0.5e-3);
}

TEST_CASE("detect: an image without a face, or of another size than the depth, is one clear error") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir();
  write_png(dir + "/blank.png", 640, 480, 8, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 0));
  expect_error(transfer_args(c, dir + "/R.obj") + " --image " + dir + "/blank.png", dir + "/blank.png: no face found",
               dir + "/R.obj");
  write_png(dir + "/small.png", 320, 240, 8, PNG_COLOR_TYPE_GRAY, std::vector<int>(320 * 240, 128));
  expect_error(transfer_args(c, dir + "/R.obj") + " --image " + dir + "/small.png", "the image is 320x240 but the depth image",
               dir + "/R.obj");
  // A wall 70 cm away: no face in its shading either.
  write_png(dir + "/empty_depth.png", 640, 480, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 700));
  expect_error("-q transfer -r " + c + "/A_neutral.obj -t " + dir + "/empty_depth.png --camera " + c +
                   "/camera.json --base-ref " + c + "/A_landmarks.txt -o " + dir + "/R.obj",
               "no face found in the shading of the depth", dir + "/R.obj");
}

TEST_CASE("detect: a model file that is not dlib's is one clear error naming it, every time it is given") {
  const std::string dir = temp_dir(), bad = dir + "/bad.dat";
  write_file(bad, "not a model\n");
  const auto r = run_mimic("landmarks " + std::string(MIMIC_SOURCE_DIR) + "/assets/heart/circle.obj --detector dlib68:model=" +
                           bad + " -o " + dir + "/a.txt");
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, bad + ": not a dlib shape predictor model ("));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  CHECK(!exists(dir + "/a.txt"));
  // The model is read once per file and process (transfer and sequence hold two detectors): a
  // file that failed fails again.
  Registry registry;
  register_builtin_plugins(registry);
  for (int k = 0; k < 2; ++k) CHECK_THROWS_AS(registry.detector.create(StrategySpec::parse("dlib68:model=" + bad)), InputError);
}

TEST_CASE("detect: two fits with both views' points detected make the unmoved points one, and not the lips a jaw moved") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir();
  const auto r = run_mimic(transfer_args(c, dir + "/R.obj") + " --target-neutral " + c + "/B_neutral_depth.png");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto report = nlohmann::json::parse(read_file(dir + "/R.report.json"));
  const auto merged = report["base_points_detected"]["merged_with_other_view"];
  CAPTURE(merged.dump());
  CHECK(merged == report["neutral_fit"]["base_points_detected"]["merged_with_other_view"]);
  // The jaw opens: the eyes and the nose stay, the lower lip drops by a centimetre.
  int upper = 0;
  for (const auto& name : merged) {
    const std::string n = name;
    CHECK(n.rfind("lower_lip", 0) != 0);
    upper += n.rfind("L_eye", 0) == 0 || n.rfind("R_eye", 0) == 0 || n.rfind("nose", 0) == 0;
  }
  CHECK(upper >= 8);
}

TEST_CASE("detect: a video without base-point files finds A's on F, goes on through a frame with no face, and says so") {
  const std::string seqs = shared_path("data/sequences");
  MIMIC_REQUIRE_SHARED(seqs);
  const std::string s = seqs + "/s01_talk_A-id0_B-id1/", dir = temp_dir();
  // Frames 0, 1, a wall 70 cm away (no face in its shading), and 3.
  write_png(dir + "/wall.png", 640, 480, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 700));
  write_file(dir + "/frames.txt", s + "depth/noisy/frame_0000.png\n" + s + "depth/noisy/frame_0001.png\n" + dir +
                                      "/wall.png\n" + s + "depth/noisy/frame_0003.png\n");
  const auto r = run_mimic("-q sequence -r " + s + "A_neutral.obj --camera " + s + "camera.json --frames " + dir +
                           "/frames.txt -o " + dir + "/out");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(read_file(dir + "/out/sequence.json"));
  REQUIRE(j["frames"].size() == 4);
  CHECK(j["frames"][1]["face_found"] == true);
  CHECK(j["frames"][2]["face_found"] == false);
  CHECK(j["frames"][3]["face_found"] == true);
  CHECK(j["inputs"]["base_reference"] == "detected: A.base_ref.txt");
  // A's points as a file a user can correct: 32 rows, and it reads back onto F.
  BasePoints a;
  read_reference_base(dir + "/out/A.base_ref.txt", read_mesh(s + "A_neutral.obj"), a);
  CHECK(a.size() == kBasePointCount);
  CHECK(exists(dir + "/out/A.glb"));
}

TEST_CASE("detect: a video's neutral frame is the neutral view, so its first frames rest at F (shared video, 24 frames)") {
  const std::string seqs = shared_path("data/sequences");
  MIMIC_REQUIRE_SHARED(seqs);
  const std::string dir = temp_dir(), out = dir + "/out";
  // B rests for frames 0-9 (the truth is F there), and the rest search looks at frames 1-19.
  const auto r = run_mimic("-q " + shared_sequence_args(dir, 0, 24, "detect") + " --obj -o " + out);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  // Measured: 0.22-0.39 mm on the mean over F's vertices, each of frames 0-4. When the neutral
  // frame was detected again after the rest search had moved the tracked face on to frame 19,
  // its points came out centimetres off, and frames 0-3 12.6, 9.5, 5.6 and 2.3 mm.
  const Points P = read_mesh(seqs + "/s01_talk_A-id0_B-id1/A_neutral.obj").positions();
  for (int k = 0; k <= 4; ++k) {
    CAPTURE(k);
    CHECK((read_mesh(frame_obj(out, k)).positions() - P).rowwise().norm().mean() < 0.001);
  }
  // What the start costs, by part: A's points found on F and the neutral view's on B are parts
  // of their own, and the parts are the whole.
  const auto neutral = nlohmann::json::parse(read_file(out + "/sequence.json"))["neutral_fit"];
  double sum = 0;
  for (const char* part : {"base_ref", "detect", "load", "fit", "precompute", "rest"}) {
    CAPTURE(part);
    REQUIRE(neutral["ms_parts"].contains(part));
    CHECK(neutral["ms_parts"][part].get<double>() > 0);
    sum += neutral["ms_parts"][part].get<double>();
  }
  CHECK(std::abs(sum - neutral["ms"].get<double>()) < 1.0);
}

TEST_CASE("detect: two fits with no base-point file at all find A's and B's, and A moves closer to its truth than doing nothing") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir();
  const auto r = run_mimic("-q transfer -r " + c + "/A_neutral.obj -t " + c + "/B_expr_depth_noisy.png --camera " + c +
                           "/camera.json --target-neutral " + c + "/B_neutral_depth.png -o " + dir + "/R.obj");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  for (const char* f : {"/R.base_ref.txt", "/R.base_target.txt", "/R.base_target_neutral.txt"}) CHECK(exists(dir + f));
  const auto report = nlohmann::json::parse(read_file(dir + "/R.report.json"));
  CHECK(report["inputs"]["base_reference"] == "detected: " + dir + "/R.base_ref.txt");
  const auto e = run_mimic("-q eval --result " + dir + "/R.obj --truth " + c + "/A_expr_groundtruth.obj --reference " + c +
                           "/A_neutral.obj --json " + dir + "/eval.json");
  REQUIRE(e.code == 0);
  const auto ev = nlohmann::json::parse(read_file(dir + "/eval.json"));
  const auto baselines = nlohmann::json::parse(read_file(c + "/case.json"))["baselines_mm"];
  const double moving = ev["moving_mean_mm"], nothing = baselines["do_nothing_active"]["mean"];
  MESSAGE("c01 noisy, every base point detected: " << moving << " mm on the moving vertices, doing nothing " << nothing);
  // c01's open mouth is dlib68's hardest view: its lower lip lands on the teeth (0.62 of doing
  // nothing measured here; the 48 shared runs' mean is 0.58 of the lower baseline).
  CHECK(moving < 0.7 * nothing);
}

TEST_CASE("detect: a bench case whose depth shows no face fails its runs with the reason, and the bench goes on") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir(), wall = dir + "/wall_case";
  // c01's files, its expression's depth a wall 70 cm away.
  std::filesystem::create_directories(wall);
  for (const auto& e : std::filesystem::directory_iterator(c))
    if (e.path().filename() != "B_expr_depth.png") std::filesystem::create_symlink(e.path(), wall / e.path().filename());
  write_png(wall + "/B_expr_depth.png", 640, 480, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 700));
  const auto r = run_mimic("-q bench --cases " + wall + " " + c + " --targets clean -p seed --detect -o " + dir + "/bench");
  CAPTURE(r.out);
  CHECK(r.code == 1);  // a failed run fails the bench, after the table is written
  const auto j = nlohmann::json::parse(read_file(dir + "/bench.json"));
  int failed = 0, scored = 0;
  for (const auto& row : j["rows"]) {
    if (row["case"] == "wall_case") {
      CHECK(row.value("error", "").find("no face found in the shading of the depth") != std::string::npos);
      ++failed;
    } else if (row["pipeline"] == "seed") {
      CHECK(row.contains("transfer"));
      ++scored;
    }
  }
  CHECK(failed == 1);
  CHECK(scored == 1);
}

TEST_CASE("detect: bench --points-only measures the detected points against the case's and runs nothing") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, dir = temp_dir();
  const auto r = run_mimic("-q bench --cases " + c + " --targets noisy --detect --points-only -o " + dir + "/points");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(read_file(dir + "/points.json"));
  CHECK(j["rows"].empty());
  const auto& b = j["detected_points"]["B"];
  CHECK(b["per_view"].size() == 1);
  CHECK(b["per_point"].contains("nose_tip"));
  CHECK(b["median_mm"].get<double>() < 6.0);  // c01 noisy: 3.9 mm measured
  expect_error("-q bench --cases " + c + " --points-only -o " + dir + "/none", "--points-only measures detected points",
               dir + "/none.json");
}
