// Base points as a landmark detector gives them (bench --base-noise): the same draws on every run
// and every standard library, pixels in the depth image, and no change at all at sigma 0.
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "helpers.hpp"
#include "mimic/eval/base_noise.hpp"

using namespace mimic;
using test::contains;
using test::read_file;
using test::run_mimic;
using test::write_file;

TEST_CASE("base noise: the normal draws are fixed by the seed, the same with every standard library") {
  // std::mt19937's words are fixed by the standard, and so is std::seed_seq: these numbers are
  // what any platform draws (std::normal_distribution would give each library's own).
  PortableNormal a(std::mt19937(5489u)), b(std::mt19937(5489u));
  const double first[4] = {a(), a(), a(), a()};
  for (double x : first) CHECK(b() == x);
  CHECK(first[0] == doctest::Approx(1.5238436000629154).epsilon(1e-14));
  CHECK(first[1] == doctest::Approx(-1.0245558280594862).epsilon(1e-14));
  // A stream is named: another name or another seed draws other numbers.
  const double s = PortableNormal(stream_rng(1, "c01/B_landmarks.txt"))();
  CHECK(s == PortableNormal(stream_rng(1, "c01/B_landmarks.txt"))());
  CHECK(s != PortableNormal(stream_rng(1, "c01/B_landmarks_neutral.txt"))());
  CHECK(s != PortableNormal(stream_rng(2, "c01/B_landmarks.txt"))());
  // Standard normal: mean 0, variance 1, within what 40,000 draws allow.
  PortableNormal n(stream_rng(7, "moments"));
  double sum = 0, sum2 = 0;
  const int N = 40000;
  for (int i = 0; i < N; ++i) {
    const double x = n();
    sum += x, sum2 += x * x;
  }
  CHECK(std::abs(sum / N) < 0.02);
  CHECK(std::abs(sum2 / N - 1.0) < 0.03);
}

TEST_CASE("base noise: 3D base points are projected into the image, moved by sigma pixels, kept on it") {
  const std::string dir = test::temp_dir();
  Camera cam;
  cam.fx = cam.fy = 500, cam.cx = 320, cam.cy = 240, cam.width = 640, cam.height = 480;
  // Four points 0.5 m in front of the camera (pixels 320 240, 370 240, 320 290, 0 0), one missing, one a pixel row.
  std::string rows = "0 0 0.5\n0.05 0 0.5\n0 0.05 0.5\n-0.32 -0.24 0.5\n";
  rows += "0 a 0 0 nan nan nan\n100.5 200.25\n";
  write_file(dir + "/b.txt", rows);
  const Eigen::MatrixX2d p = noisy_base_pixels(dir + "/b.txt", cam, 1.5, 1, "b", "--base-noise");
  REQUIRE(p.rows() == 6);
  // The same seed and stream give the same points on every run; another seed others.
  CHECK(base_pixels_text(p) == base_pixels_text(noisy_base_pixels(dir + "/b.txt", cam, 1.5, 1, "b", "--base-noise")));
  CHECK_FALSE(p.topRows(3).isApprox(noisy_base_pixels(dir + "/b.txt", cam, 1.5, 2, "b", "--base-noise").topRows(3)));
  const double exact[6][2] = {{320, 240}, {370, 240}, {320, 290}, {0, 0}, {0, 0}, {100.5, 200.25}};
  for (int l : {0, 1, 2, 5}) {
    CAPTURE(l);
    const double du = p(l, 0) - exact[l][0], dv = p(l, 1) - exact[l][1];
    CHECK(std::hypot(du, dv) > 0);  // sigma > 0 moves every point
    CHECK(std::hypot(du, dv) < 6 * 1.5);
  }
  CHECK(p(3, 0) >= -0.5);  // the corner's noise may push it off the image: it stays on it
  CHECK(p(3, 1) >= -0.5);
  CHECK_FALSE(p.row(4).allFinite());  // missing stays missing
  // Written for --base-target: pixel rows, the missing one as nan.
  const std::string text = base_pixels_text(p);
  CHECK(contains(text, "\nnan nan\n"));
  CHECK(contains(test::input_error_of([&] { noisy_base_pixels(dir + "/b.txt", cam, 0.0, 1, "b", "--base-noise"); }),
                 "--base-noise must be a positive number of pixels"));
}

namespace {
// A bench of shared c01's clean target, one fit, with `extra`; its rows without the times.
nlohmann::json bench_rows(const std::string& out, const std::string& extra) {
  const std::string c01 = test::shared_faces() + "/c01_jaw_open_A-id0_B-id1";
  const auto r = run_mimic("-q bench --cases " + c01 + " --targets clean -o " + out + " " + extra);
  CAPTURE(extra);
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  nlohmann::json rows = nlohmann::json::parse(read_file(out + ".json"))["rows"];
  for (auto& row : rows)
    for (const char* k : {"ms", "wall_ms", "peak_mb"}) row.erase(k);
  return rows;
}
}  // namespace

TEST_CASE("base noise: bench --base-noise 0 is the clean bench exactly, a seed always the same points, sigma > 0 others") {
  const std::string faces = test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  const std::string dir = test::temp_dir();
  const nlohmann::json clean = bench_rows(dir + "/clean", "");
  CHECK(bench_rows(dir + "/zero", "--base-noise 0") == clean);
  // The perturbed base points are written where the child transfers read them (--keep keeps them).
  const nlohmann::json noisy = bench_rows(dir + "/noisy", "--base-noise 1.5 --keep " + dir + "/kept1");
  CHECK(bench_rows(dir + "/again", "--base-noise 1.5 --keep " + dir + "/kept2") == noisy);
  const std::string points = read_file(dir + "/kept1/c01_jaw_open_A-id0_B-id1-clean-base.txt");
  CHECK(contains(points, "# u v"));
  CHECK(points == read_file(dir + "/kept2/c01_jaw_open_A-id0_B-id1-clean-base.txt"));
  REQUIRE(noisy.size() == 2);  // doing nothing, and the fit
  CHECK(noisy[1]["fit"]["shape"]["face_mean_mm"] != clean[1]["fit"]["shape"]["face_mean_mm"]);
  CHECK(noisy[1]["transfer"]["moving_mean_mm"] != clean[1]["transfer"]["moving_mean_mm"]);
  CHECK(nlohmann::json::parse(read_file(dir + "/noisy.json"))["settings"]["base_noise"] == 1.5);
  // Another seed, other points.
  bench_rows(dir + "/seed2", "--base-noise 1.5 --base-noise-seed 2 --keep " + dir + "/kept3");
  CHECK(points != read_file(dir + "/kept3/c01_jaw_open_A-id0_B-id1-clean-base.txt"));
  test::expect_error("-q bench --cases " + faces + " -o " + dir + "/bad --base-noise-seed 3",
                     "--base-noise-seed seeds the noise of --base-noise, and there is none", dir + "/bad.json");
}
