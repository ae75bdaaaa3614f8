// The face job end to end on a shared case, and the face-specific bad inputs. Each test needs
// ../shared/data/faces, and CTest reports it as skipped where that is absent (MIMIC_REQUIRE_SHARED).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "helpers.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/geometry/crossings.hpp"
#include "png_writer.hpp"

using namespace mimic::test;

namespace {
const char* kCase = "/c01_jaw_open_A-id0_B-id1";

std::string transfer_args(const std::string& c, const std::string& out, const std::string& target,
                          const std::string& camera, const std::string& base_target) {
  return "-q transfer -r " + c + "/A_neutral.obj -t " + target + " --camera " + camera + " --base-ref " + c +
         "/A_landmarks.txt --base-target " + base_target + " -o " + out;
}
}  // namespace

TEST_CASE("faces: the seed pipeline fits a shared case better than doing nothing, without crossing itself") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string out = temp_dir() + "/bench";
  const auto r = run_mimic("bench --cases " + faces + kCase + " -p seed --targets clean noisy -o " + out);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  // Not on a terminal, the progress is a plain line as each run starts.
  CHECK(r.out.find("run 1/2: c01_jaw_open_A-id0_B-id1 clean seed") != std::string::npos);
  CHECK(r.out.find("run 2/2: c01_jaw_open_A-id0_B-id1 noisy") != std::string::npos);
  const auto j = nlohmann::json::parse(read_file(out + ".json"));
  REQUIRE(j["rows"].size() == 4);  // do-nothing and the seed, clean and noisy
  for (const char* kind : {"clean", "noisy"}) {
    double nothing = -1, seed = -1;
    for (const auto& row : j["rows"]) {
      if (row["target"] != kind) continue;
      if (row["pipeline"] == "do-nothing") nothing = row["fit"]["mean_mm"];
      else {
        seed = row["fit"]["mean_mm"];
        CHECK(row["transfer"]["self_intersections_introduced"] == 0);
        CHECK(row["transfer"]["flipped_triangles"] == 0);
        CHECK(row["ms"]["search"].get<double>() > 0);
      }
    }
    CAPTURE(kind);
    CHECK(seed > 0);
    CHECK(seed < nothing);
  }
  CHECK(read_file(out + ".md").find("| c01_jaw_open_A-id0_B-id1 | clean | do-nothing |") != std::string::npos);
}

TEST_CASE("faces: the default one fit gets the face's shape nearer than the seed does, and crosses nowhere") {
  // The smile: without a guard its fit crosses itself at 240 triangle pairs; guarded after
  // every step (the seed) whole regions stay behind. The default guards once, at the end.
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string out = temp_dir() + "/bench";
  const auto r = run_mimic("bench --cases " + faces + "/c04_smile_A-id0_B-id1 -p seed -p default --targets clean noisy -o " + out);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(read_file(out + ".json"));
  for (const char* kind : {"clean", "noisy"}) {
    CAPTURE(kind);
    std::map<std::string, double> face;  // pipeline -> fit shape on the face, mm
    for (const auto& row : j["rows"]) {
      if (row["target"] != kind) continue;
      face[row["pipeline"]] = row["fit"]["shape"]["face_mean_mm"];
      if (row["pipeline"] == "default") {
        CHECK(row["transfer"]["self_intersections_introduced"] == 0);
        CHECK(row["ms"]["guard"].get<double>() > 0);
      }
    }
    MESSAGE(std::string(kind) << ": face shape, doing nothing " << face["do-nothing"] << ", seed " << face["seed"] << ", default "
                 << face["default"] << " mm");
    CHECK(face["default"] < face["seed"] - 0.3);
    CHECK(face["seed"] < face["do-nothing"]);
  }
}

TEST_CASE("faces: bad depth inputs give one clear message and exit 2") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, d = temp_dir(), out = d + "/R.obj";
  auto expect = [&](const std::string& args, const std::string& needle) {
    const auto r = run_mimic(args);
    CAPTURE(args);
    CAPTURE(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(needle) != std::string::npos);
    CHECK_FALSE(exists(out));
  };
  write_png(d + "/eight.png", 640, 480, 8, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 100));
  expect(transfer_args(c, out, d + "/eight.png", c + "/camera.json", c + "/B_landmarks.txt"), "8-bit");
  write_png(d + "/zeros.png", 640, 480, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(640 * 480, 0));
  expect(transfer_args(c, out, d + "/zeros.png", c + "/camera.json", c + "/B_landmarks.txt"), "no valid depth");
  write_file(d + "/camera.json", R"({"fy": 525, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480, "depth_scale": 0.001})");
  expect(transfer_args(c, out, c + "/B_expr_depth.png", d + "/camera.json", c + "/B_landmarks.txt"), "fx");
  std::string pixels;
  for (int l = 0; l < 32; ++l) pixels += std::to_string(300 + l) + " " + (l == 5 ? "900" : "200") + "\n";
  write_file(d + "/pixels.txt", pixels);
  expect(transfer_args(c, out, c + "/B_expr_depth.png", c + "/camera.json", d + "/pixels.txt"), "outside the 640x480 image");
  expect("-q transfer -r " + c + "/A_neutral.obj -t " + c + "/B_expr_depth.png --base-ref " + c +
             "/A_landmarks.txt --base-target " + c + "/B_landmarks.txt -o " + out,
         "needs --camera");
}

TEST_CASE("faces: base points as pixels are looked up in the depth image") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // The shared B landmarks, projected to pixels with the case's camera.
  const std::string c = faces + kCase, d = temp_dir();
  const Eigen::MatrixX2d px = projected_base_points(c);
  std::string pixels;
  for (int l = 0; l < px.rows(); ++l) pixels += std::to_string(px(l, 0)) + " " + std::to_string(px(l, 1)) + "\n";
  write_file(d + "/pixels.txt", pixels);
  auto run = [&](const std::string& name, const std::string& base_target) {
    const auto r = run_mimic(transfer_args(c, d + "/" + name + ".obj", c + "/B_expr_depth.png", c + "/camera.json",
                                           base_target) + " -k 1");
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    return nlohmann::json::parse(read_file(d + "/" + name + ".report.json"));
  };
  const auto by_pixel = run("pixels", d + "/pixels.txt"), by_point = run("points", c + "/B_landmarks.txt");
  CHECK(by_pixel["inputs"]["base_points_usable"].get<int>() == by_point["inputs"]["base_points_usable"].get<int>());
  CHECK(by_point["schedule"]["pull"] == "plane");  // --pull auto on a depth image
  // As good as the 3D points: the pixels' depth lookup lands within the depth's quantisation of
  // the points, so both runs align T alike and end at nearly the same R. Measured: base-point
  // residuals 6e-5 mm apart, R 0.025 mm apart on the mean and 3.1 mm at the one vertex most apart
  // (where the two runs' pairs differ); asserted with margin.
  const double rms_pixel = by_pixel["alignment"]["rms_after"], rms_point = by_point["alignment"]["rms_after"];
  const mimic::Points R_pixel = mimic::read_mesh(d + "/pixels.obj").positions();
  const mimic::Points R_point = mimic::read_mesh(d + "/points.obj").positions();
  const Eigen::VectorXd apart = (R_pixel - R_point).rowwise().norm();
  MESSAGE("base-point rms after alignment: pixels " << rms_pixel * 1000 << " mm, points " << rms_point * 1000
          << " mm; R apart: mean " << apart.mean() * 1000 << " mm, max " << apart.maxCoeff() * 1000 << " mm");
  CHECK(std::abs(rms_pixel - rms_point) < 1e-5);
  CHECK(apart.mean() < 1e-4);
  CHECK(apart.maxCoeff() < 6e-3);
}

TEST_CASE("faces: with B's neutral image, two fits put the jaw on A's face at under half of either baseline") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string c = faces + kCase, d = temp_dir(), out = d + "/bench";
  const auto r = run_mimic("-q bench --cases " + c + " --targets clean --pull plane --transfer displacement -o " + out +
                           " --keep " + d + "/runs -p closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(read_file(out + ".json"));
  const auto base = nlohmann::json::parse(read_file(c + "/case.json"))["baselines_mm"];
  const double nothing = base["do_nothing_active"]["mean"], gap = base["identity_gap_active"]["mean"];
  int two_fit_rows = 0;
  for (const auto& row : j["rows"]) {
    if (row["pipeline"] == "do-nothing") continue;
    ++two_fit_rows;
    const double moving = row["transfer"]["moving_mean_mm"];
    MESSAGE("two fits, moving vertices: " << moving << " mm (do nothing " << nothing << ", identity gap " << gap << ")");
    CHECK(moving < 0.5 * std::min(nothing, gap));
    CHECK(row["transfer"]["self_intersections_introduced"] == 0);
    // The fit columns judge the expression fit R1 (B's face) against B's truth, not R (A's face),
    // and its RMS to T is the one the run measured, with T aligned as the run aligned it.
    const std::string stem = d + "/runs/" + std::string(kCase + 1) + "-clean-0-0";
    const auto truth = mimic::read_mesh(c + "/B_expr_groundtruth.obj").positions();
    auto mean_mm = [&](const std::string& mesh) {
      return 1000 * (mimic::read_mesh(mesh).positions() - truth).rowwise().norm().mean();
    };
    CHECK(row["fit"]["of"] == "R.fit_expression");
    CHECK(row["fit"]["mean_mm"].get<double>() == doctest::Approx(mean_mm(stem + ".fit_expression.obj")).epsilon(1e-6));
    CHECK(std::abs(row["fit"]["mean_mm"].get<double>() - mean_mm(stem + ".obj")) > 0.5);
    const auto report = nlohmann::json::parse(read_file(stem + ".report.json"));
    CHECK(row["fit"]["rms_mm"].get<double>() ==
          doctest::Approx(1000 * report["totals"]["final_rms"].get<double>()).epsilon(1e-9));
    // The markdown table has every phase the JSON has, the transfer's included.
    const std::string md = read_file(out + ".md");
    CHECK(contains(md, "| deform | guard | measure | transfer | total (ms) |"));
    char cells[64];
    std::snprintf(cells, sizeof cells, "| %.0f | %.0f | %.0f |", row["ms"]["guard"].get<double>(),
                  row["ms"]["measure"].get<double>(), row["ms"]["transfer"].get<double>());
    CHECK(contains(md, cells));
    CHECK(row["ms"]["transfer"].get<double>() > 0);
  }
  CHECK(two_fit_rows == 1);
}

TEST_CASE("faces: with B's neutral image, the skin's slide from the depth follows a brow raise the fits barely see") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // The brows move 8 mm and more along the forehead, where the depth's normals see 2-3 mm of it.
  const std::string c = faces + "/c07_brow_raise_A-id0_B-id1", d = temp_dir();
  auto moving = [&](const std::string& extra, const std::string& name) {
    const auto r = run_mimic("-q bench --cases " + c + " --targets clean -p two-fits --transfer displacement -o " + d + "/" +
                             name + " --keep " + d + "/" + name + "-runs " + extra);
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(read_file(d + "/" + name + ".json"));
    const auto report = nlohmann::json::parse(read_file(d + "/" + name + "-runs/c07_brow_raise_A-id0_B-id1-clean-0-0.report.json"));
    return std::make_pair(j["rows"][1]["transfer"]["moving_mean_mm"].get<double>(), report["transfer_slide"]["nodes"].get<int>());
  };
  const auto [with, nodes] = moving("", "slide");
  const auto [without, none] = moving("--flow-spacing 0", "no-slide");
  MESSAGE("brow raise, moving vertices: " << with << " mm with the slide (" << nodes << " nodes), " << without << " without");
  CHECK(with < without - 0.2);
  CHECK(nodes > 100);
  CHECK(none == 0);
}

namespace {
// x -> T x for a 4 x 4 row-major JSON matrix.
mimic::Similarity pose(const nlohmann::json& m) {
  mimic::Similarity S;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) S.rotation(r, c) = m[r][c];
    S.translation[r] = m[r][3];
  }
  return S;
}

// How far apart two head poses are, in mm: the mean over F's vertices x (metres, the model
// frame A and B share) of |a(x) - b(x)|. A pose error shows where it matters, on the face it
// moves, in one number whatever mix of rotation and translation it is.
double pose_gap_mm(const mimic::Points& F, const mimic::Similarity& a, const mimic::Similarity& b) {
  double sum = 0;
  for (int v = 0; v < F.rows(); ++v) {
    const mimic::Vec3 x = F.row(v).transpose();
    sum += (a.apply(x) - b.apply(x)).norm();
  }
  return 1000.0 * sum / static_cast<double>(F.rows());
}
}  // namespace

TEST_CASE("faces: the expression view lands on the neutral one at B's true relative head pose") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // The smile: it moves the nose wings and the eye corners, the base points the alignment to A
  // trusts, so those alone put B's two views 2-3 mm apart.
  const std::string c = faces + "/c04_smile_A-id0_B-id1";
  mimic::JobOptions job;
  job.reference = c + "/A_neutral.obj";
  job.target = c + "/B_expr_depth.png";
  job.camera = c + "/camera.json";
  job.base_reference = c + "/A_landmarks.txt";
  job.base_target = c + "/B_landmarks.txt";
  job.target_neutral = c + "/B_neutral_depth.png";
  job.base_target_neutral = c + "/B_landmarks_neutral.txt";
  const mimic::Inputs neutral = mimic::load_inputs(job.neutral_view());
  const auto truth = nlohmann::json::parse(read_file(c + "/B_pose_groundtruth.json"));  // to judge only
  const mimic::Similarity model_to_expr = pose(truth["B_expr"]["T_cam_from_model"]);
  const mimic::Similarity model_to_neutral = pose(truth["B_neutral"]["T_cam_from_model"]);
  // Where each view puts B's model, through its true pose and then its alignment: the same
  // place when the views agree as B's true poses do.
  auto gap_mm = [&](const mimic::Inputs& expr) {
    return pose_gap_mm(neutral.F.positions(), mimic::compose(model_to_expr, expr.alignment.transform),
                       mimic::compose(model_to_neutral, neutral.alignment.transform));
  };
  for (int icp : {0, 30}) {
    mimic::JobOptions o = job;
    o.neutral_icp = icp;
    mimic::Inputs expr = mimic::load_inputs(o);
    mimic::align_to_neutral(expr, neutral, o);
    const double gap = gap_mm(expr);
    MESSAGE("ICP rounds " << icp << ": the two views disagree by " << gap << " mm");
    if (icp == 0) CHECK(gap > 1.0);
    else CHECK(gap < 0.5);
  }
}

TEST_CASE("faces: with B's neutral image, the smile's pressed lips move together rather than cross") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // A = id7, whose closed lips are pressed into each other in F: the smile presses them on,
  // past F's own contact (OwnCrossings), and untangle moves them together.
  const std::string c = faces + "/t06_smile_A-id7_B-id5", dir = temp_dir();
  // Two fits of the smile into dir/NAME.obj; its report and its evaluation against A's truth.
  auto smile = [&](const std::string& name, const std::string& extra) {
    const std::string out = dir + "/" + name + ".obj";
    const auto r = run_mimic(transfer_args(c, out, c + "/B_expr_depth.png", c + "/camera.json", c + "/B_landmarks.txt") +
                             " --target-neutral " + c + "/B_neutral_depth.png --base-target-neutral " + c +
                             "/B_landmarks_neutral.txt --pull plane " + extra + " --pipeline "
                             "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03");
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    REQUIRE(run_mimic("eval --result " + out + " --truth " + c + "/A_expr_groundtruth.obj --reference " + c +
                      "/A_neutral.obj --json " + out + ".eval.json").code == 0);
    return std::pair{nlohmann::json::parse(read_file(dir + "/" + name + ".report.json")),
                     nlohmann::json::parse(read_file(out + ".eval.json"))};
  };
  const auto [rep, ev] = smile("smile", "");
  CHECK(rep["transfer_untangled"].get<int>() > 0);
  CHECK(rep["transfer_held_back"].get<int>() == 0);
  const auto base = nlohmann::json::parse(read_file(c + "/case.json"))["baselines_mm"];
  CAPTURE(ev.dump());
  CHECK(ev["self_intersections_introduced"].get<int>() == 0);
  CHECK(ev["moving_mean_mm"].get<double>() < 0.6 * base["do_nothing_active"]["mean"].get<double>());

  // Held back only (--untangle-rounds 0), the guard keeps the crossing lips at F and tears the
  // mouth open: more vertices held back, and a worse mouth (docs/two-fits.md, "Contacts, then the guard").
  const auto [trep, tev] = smile("torn", "--untangle-rounds 0");
  CHECK(trep["transfer_untangled"].get<int>() == 0);
  CHECK(trep["transfer_held_back"].get<int>() > rep["transfer_untangled"].get<int>());
  CHECK(tev["self_intersections_introduced"].get<int>() == 0);
  CHECK(tev["moving_mean_mm"].get<double>() > ev["moving_mean_mm"].get<double>() + 0.3);
}

TEST_CASE("faces: aligning on the nose and eye corners puts B's head nearer its true pose than all base points") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // The head-pose error the README quotes, per target: pose_gap_mm between B's true pose
  // followed by mimic's alignment (camera -> F's frame) and no motion at all. It is zero when
  // the alignment undoes B's true head pose exactly. B_pose_groundtruth.json is read only here.
  std::vector<std::string> cases;
  for (const auto& e : std::filesystem::directory_iterator(faces))
    if (e.is_directory()) cases.push_back(e.path().string());
  std::sort(cases.begin(), cases.end());
  REQUIRE(!cases.empty());  // every case the shared data holds: all identity pairs
  double sum_auto = 0, sum_all = 0, worst_auto = 0, worst_all = 0;
  for (const auto& c : cases) {
    const auto truth = nlohmann::json::parse(read_file(c + "/B_pose_groundtruth.json"));
    const mimic::Similarity model_to_camera = pose(truth["B_expr"]["T_cam_from_model"]);
    for (const std::string sfx : {"", "_noisy"}) {
      double error[2];
      for (int all = 0; all < 2; ++all) {
        mimic::JobOptions job;  // as `mimic transfer` and `mimic bench` align
        job.reference = c + "/A_neutral.obj";
        job.target = c + "/B_expr_depth" + sfx + ".png";
        job.camera = c + "/camera.json";
        job.base_reference = c + "/A_landmarks.txt";
        job.base_target = c + "/B_landmarks" + sfx + ".txt";
        job.align_points = all ? "all" : "auto";
        const mimic::Inputs in = mimic::load_inputs(job);
        error[all] = pose_gap_mm(in.F.positions(), mimic::compose(model_to_camera, in.alignment.transform), {});
      }
      MESSAGE(std::filesystem::path(c).filename().string() << (sfx[0] ? " noisy" : " clean") << ": head-pose error "
                                                           << error[0] << " mm (nose and eye corners), " << error[1]
                                                           << " mm (all base points, robust)");
      sum_auto += error[0], sum_all += error[1];
      worst_auto = std::max(worst_auto, error[0]), worst_all = std::max(worst_all, error[1]);
    }
  }
  const double n = 2.0 * static_cast<double>(cases.size());
  MESSAGE("mean head-pose error over " << n << " targets: " << sum_auto / n << " mm (nose and eye corners), "
                                       << sum_all / n << " mm (all base points); worst " << worst_auto << " and "
                                       << worst_all << " mm");
  CHECK(sum_auto < sum_all);
  CHECK(worst_auto < worst_all);
}

TEST_CASE("faces: the smile on a mesh four times as dense fits as the 9.4k one does, counted in face edges") {
  const std::string faces = shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  // A's neutral mesh and B's truth, Loop-subdivided once (37k vertices): a subdivision depends on
  // the topology alone, so the truth stays exact, and the original vertices keep their ids, so
  // the base points and the narrow face (ids 0..6705) stay what they were.
  // A = id7, whose closed lips are pressed into each other in F: the smile presses them on,
  // past F's own contact (OwnCrossings), and untangle moves them together.
  const std::string c = faces + "/t06_smile_A-id7_B-id5", dir = temp_dir();
  for (const char* name : {"A_neutral", "B_expr_groundtruth"}) {
    mimic::TriMesh m = mimic::read_mesh(c + "/" + name + ".obj").openmesh();
    OpenMesh::Subdivider::Uniform::LoopT<mimic::TriMesh, double> loop;
    loop.attach(m);
    loop(1);
    loop.detach();
    REQUIRE(OpenMesh::IO::write_mesh(m, dir + "/" + name + ".obj", OpenMesh::IO::Options(), 10));
  }
  // The fit's face shape (mm) and how many vertices the guard held back, for F and truth in `at`.
  auto fit = [&](const std::string& at, const std::string& extra) {
    const std::string out = dir + "/R" + std::to_string(std::hash<std::string>{}(at + extra)) + ".obj";
    const auto r = run_mimic("-q transfer -r " + at + "/A_neutral.obj -t " + c + "/B_expr_depth.png --camera " + c +
                             "/camera.json --base-ref " + c + "/A_landmarks.txt --base-target " + c +
                             "/B_landmarks.txt -o " + out + " " + extra);
    CAPTURE(r.out);
    REQUIRE(r.code == 0);
    const auto e = run_mimic("eval --result " + out + " --truth " + at + "/B_expr_groundtruth.obj --reference " + at +
                             "/A_neutral.obj --face-vertices 6706 --json " + out + ".json");
    REQUIRE(e.code == 0);
    const auto report = nlohmann::json::parse(read_file(out.substr(0, out.size() - 4) + ".report.json"));
    return std::make_pair(nlohmann::json::parse(read_file(out + ".json"))["shape"]["face_mean_mm"].get<double>(),
                          report["iterations"].back()["held_back"].get<int>());
  };
  const auto coarse = fit(c, ""), dense = fit(dir, ""), dense_mesh_edges = fit(dir, "--edge-unit mesh");
  MESSAGE("face shape (mm): 9.4k " << coarse.first << ", 37k " << dense.first << ", 37k in its own edges "
                                   << dense_mesh_edges.first << " (held back: " << dense.second << ", "
                                   << dense_mesh_edges.second << ")");
  CHECK(dense.first < coarse.first + 0.05);
  CHECK(dense.second == 0);  // untangle undid every crossing: the guard held nothing back
  // Counted in its own edges the denser fit searches half as far, weighs the depth and the base
  // points otherwise and pulls a base point's patch half as wide: worse by about 0.2 mm.
  CHECK(dense_mesh_edges.first > dense.first + 0.1);
}
