// Depth images as targets: camera.json, 16-bit PNGs, back-projection, grid normals, borders.
#include <algorithm>
#include <cmath>
#include <doctest/doctest.h>
#include <filesystem>
#include <functional>
#include <random>

#include "helpers.hpp"
#include "png_writer.hpp"
#include "mimic/depth/depth.hpp"
#include "mimic/core/error.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"

using namespace mimic;
using mimic::test::write_png;

namespace {

using test::contains;
using test::input_error_of;

void write_depth_png(const std::string& path, const DepthImage& d, bool interlaced = false) {
  write_png(path, d.width, d.height, 16, PNG_COLOR_TYPE_GRAY, std::vector<int>(d.z.begin(), d.z.end()), interlaced);
}

// A small wide-angle camera with 10 µm depth units: normals from quantised depth are then good
// to a few 1e-4 (the quantisation error of a tangent is about fx / raw).
Camera small_camera(int w = 40, int h = 30, double f = 20) {
  Camera c;
  c.width = w, c.height = h;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0, c.cy = (h - 1) / 2.0;
  c.depth_scale = 1e-5;
  return c;
}

// The viewing ray through pixel (u, v), scaled to z = 1.
Vec3 ray(const Camera& c, int u, int v) { return Vec3((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0); }

// Renders z(u, v) (metres, 0 or NaN = no data) into a depth image in the camera's units.
DepthImage render(const Camera& c, const std::function<double(int, int)>& z) {
  DepthImage d;
  d.width = c.width, d.height = c.height;
  d.z.resize(static_cast<size_t>(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double zz = z(u, v);
      d.z[static_cast<size_t>(v) * c.width + u] =
          std::isfinite(zz) ? static_cast<uint16_t>(std::lround(zz / c.depth_scale)) : 0;
    }
  return d;
}

// Depth of the plane through `p0` with unit normal `n` (facing the camera) along pixel rays.
std::function<double(int, int)> plane(const Camera& c, const Vec3& n, const Vec3& p0) {
  return [=](int u, int v) { return n.dot(p0) / n.dot(ray(c, u, v)); };
}

const Vec3 kTilt = Vec3(0.2, 0.1, -1).normalized();  // a plane normal facing the camera

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

void check_unit_finite_normals(const Target& T) {
  REQUIRE(T.normals.rows() == T.size());
  int bad = 0;
  for (int j = 0; j < T.size(); ++j) {
    const Vec3 n = T.normals.row(j).transpose();
    if (!n.allFinite() || std::abs(n.norm() - 1) > 1e-9 || n.dot(-Vec3(T.points.row(j))) <= 0) ++bad;
  }
  CHECK_MESSAGE(bad == 0, bad << " normals are not unit, finite and facing the camera");
}

double max_normal_error(const Target& T, const Vec3& n) {
  double e = 0;
  for (int j = 0; j < T.size(); ++j) e = std::max(e, (T.normals.row(j).transpose() - n).norm());
  return e;
}

}  // namespace

TEST_CASE("depth: back-projection of the shared depth images equals their clouds") {
  const std::string faces = test::shared_faces();
  MIMIC_REQUIRE_SHARED(faces);
  std::vector<std::string> cases;
  for (const auto& e : std::filesystem::directory_iterator(faces))
    if (e.is_directory() && test::exists(e.path().string() + "/camera.json")) cases.push_back(e.path().string());
  std::sort(cases.begin(), cases.end());
  REQUIRE(!cases.empty());

  for (const auto& dir : cases)
    for (const std::string suffix : {"", "_noisy"}) {
      CAPTURE(dir);
      CAPTURE(suffix);
      const Camera cam = read_camera(dir + "/camera.json");
      CHECK(cam.width == 640);
      CHECK(cam.height == 480);
      const DepthImage depth = read_depth_png(dir + "/B_expr_depth" + suffix + ".png");
      const Target T = depth_to_target(depth, cam, DepthOptions{}, "B_expr_depth" + suffix + ".png");
      const Target cloud = read_target(dir + "/B_expr_cloud" + suffix + ".ply");
      REQUIRE(T.size() == cloud.size());
      double worst = 0;
      for (int j = 0; j < T.size(); ++j) worst = std::max(worst, (T.points.row(j) - cloud.points.row(j)).norm());
      CHECK(worst < 1e-6);
      check_unit_finite_normals(T);
      CHECK(T.on_border.size() == static_cast<size_t>(T.size()));
      CHECK(T.index().size() == T.size());
    }
}

TEST_CASE("depth: 16-bit PNG round trip keeps every sample") {
  const Camera cam = small_camera();
  const DepthImage d = render(cam, plane(cam, kTilt, Vec3(0, 0, 0.45)));
  const std::string dir = test::temp_dir();
  for (const bool interlaced : {false, true}) {
    CAPTURE(interlaced);
    write_depth_png(dir + "/plane.png", d, interlaced);
    const DepthImage r = read_depth_png(dir + "/plane.png");
    CHECK(r.width == d.width);
    CHECK(r.height == d.height);
    CHECK(r.z == d.z);  // samples well above 255: catches a byte-order mistake
  }
}

TEST_CASE("depth: grid normals of a tilted plane equal its normal") {
  const Camera cam = small_camera();
  const Target T = depth_to_target(render(cam, plane(cam, kTilt, Vec3(0, 0, 0.45))), cam, {}, "plane");
  CHECK(T.size() == cam.width * cam.height);
  check_unit_finite_normals(T);
  CHECK(max_normal_error(T, kTilt) < 1e-3);
  // Only the image edge is a border.
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const bool edge = u == 0 || v == 0 || u == cam.width - 1 || v == cam.height - 1;
      CHECK(T.on_border[v * cam.width + u] == edge);
    }
}

TEST_CASE("depth: grid normals of a sphere are radial") {
  const Camera cam = small_camera(160, 120, 150);
  const Vec3 C(0.02, -0.01, 0.55);
  const double R = 0.1;
  auto sphere = [&](int u, int v) {  // nearer intersection of the ray with the sphere
    const Vec3 r = ray(cam, u, v);
    const double b = r.dot(C), disc = b * b - r.squaredNorm() * (C.squaredNorm() - R * R);
    return disc < 0 ? 0.0 : (b - std::sqrt(disc)) / r.squaredNorm();
  };
  const Target T = depth_to_target(render(cam, sphere), cam, {}, "sphere");
  check_unit_finite_normals(T);
  double sum = 0, worst = 0;
  int n = 0;
  for (int j = 0; j < T.size(); ++j) {
    const Vec3 p = T.points.row(j).transpose();
    const Vec3 radial = (p - C).normalized();
    if (radial.dot(-p.normalized()) < std::cos(60 * M_PI / 180)) continue;  // near the silhouette
    const double a = angle(T.normals.row(j).transpose(), radial) * 180 / M_PI;
    sum += a, worst = std::max(worst, a), ++n;
  }
  REQUIRE(n > 1000);
  CHECK(sum / n < 2.0);
  CHECK(worst < 5.0);
}

TEST_CASE("depth: a hole gives finite normals and a border around it") {
  const Camera cam = small_camera();
  const auto flat = plane(cam, kTilt, Vec3(0, 0, 0.45));
  auto in_hole = [](int u, int v) { return u >= 15 && u < 20 && v >= 10 && v < 15; };
  const DepthImage d = render(cam, [&](int u, int v) { return in_hole(u, v) ? 0.0 : flat(u, v); });
  const Target T = depth_to_target(d, cam, {}, "holed plane");
  REQUIRE(T.size() == cam.width * cam.height - 25);
  check_unit_finite_normals(T);
  CHECK(max_normal_error(T, kTilt) < 1e-3);  // one-sided differences at the hole edge

  int j = 0;  // points follow raster order, skipping the hole
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      if (in_hole(u, v)) continue;
      const bool edge = u == 0 || v == 0 || u == cam.width - 1 || v == cam.height - 1;
      const bool by_hole = in_hole(u - 1, v) || in_hole(u + 1, v) || in_hole(u, v - 1) || in_hole(u, v + 1);
      CAPTURE(u);
      CAPTURE(v);
      CHECK(T.on_border[j++] == (edge || by_hole));
    }

  SUBCASE("an isolated pixel faces the camera") {
    const DepthImage one = render(cam, [&](int u, int v) { return u == 7 && v == 9 ? 0.5 : 0.0; });
    const Target P = depth_to_target(one, cam, {}, "one pixel");
    REQUIRE(P.size() == 1);
    const Vec3 p = P.points.row(0).transpose();
    CHECK((P.normals.row(0).transpose() - (-p.normalized())).norm() < 1e-12);
    CHECK(P.on_border[0] == 1);
  }
}

TEST_CASE("depth: a depth jump does not smear normals across it") {
  const Camera cam = small_camera();
  const Vec3 nA = Vec3(0.1, 0.05, -1).normalized(), nB = Vec3(-0.1, 0.05, -1).normalized();
  const auto near = plane(cam, nA, Vec3(0, 0, 0.40)), far = plane(cam, nB, Vec3(0, 0, 0.55));
  const int split = cam.width / 2;  // u < split sees the near plane
  const DepthImage d = render(cam, [&](int u, int v) { return u < split ? near(u, v) : far(u, v); });
  const Target T = depth_to_target(d, cam, {}, "step");
  REQUIRE(T.size() == cam.width * cam.height);
  check_unit_finite_normals(T);
  double worst = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const int j = v * cam.width + u;
      worst = std::max(worst, (T.normals.row(j).transpose() - (u < split ? nA : nB)).norm());
      if (u == split - 1 || u == split) CHECK(T.on_border[j] == 1);  // both sides of the edge
    }
  CHECK(worst < 1e-3);

  // Without the jump test the edge columns are smeared: the check above is not vacuous.
  DepthOptions all_connected;
  all_connected.jump = 1e9;
  const Target S = depth_to_target(d, cam, all_connected, "step");
  const int j = (cam.height / 2) * cam.width + split - 1;
  CHECK(angle(S.normals.row(j).transpose(), nA) > 0.2);
  CHECK(S.on_border[j] == 0);
}

TEST_CASE("depth: stride, roi and depth range reduce the point set") {
  const Camera cam = small_camera();
  const DepthImage d = render(cam, plane(cam, kTilt, Vec3(0, 0, 0.45)));
  const Target full = depth_to_target(d, cam, {}, "plane");
  const int W = cam.width;
  auto full_point = [&](int u, int v) { return Vec3(full.points.row(v * W + u).transpose()); };

  SUBCASE("stride keeps every stride-th pixel in u and v") {
    DepthOptions o;
    o.stride = 3;
    const Target T = depth_to_target(d, cam, o, "plane");
    const int nu = (W + 2) / 3, nv = (cam.height + 2) / 3;  // 14 x 10
    REQUIRE(T.size() == nu * nv);
    for (int k = 0; k < nv; ++k)
      for (int i = 0; i < nu; ++i)
        CHECK((T.points.row(k * nu + i).transpose() - full_point(3 * i, 3 * k)).norm() == 0);
    CHECK(max_normal_error(T, kTilt) < 1e-3);
  }
  SUBCASE("roi keeps the half-open window, whose edge is a border") {
    DepthOptions o;
    o.roi = {10, 5, 30, 25};
    const Target T = depth_to_target(d, cam, o, "plane");
    REQUIRE(T.size() == 20 * 20);
    for (int k = 0; k < 20; ++k)
      for (int i = 0; i < 20; ++i) {
        const int j = k * 20 + i;
        CHECK((T.points.row(j).transpose() - full_point(10 + i, 5 + k)).norm() == 0);
        CHECK(T.on_border[j] == (i == 0 || k == 0 || i == 19 || k == 19));
      }
  }
  SUBCASE("depth range drops nearer and farther pixels") {
    DepthOptions o;
    o.min_depth = 0.42;
    o.max_depth = 0.50;
    const Target T = depth_to_target(d, cam, o, "plane");
    int expected = 0;
    for (int j = 0; j < full.size(); ++j) expected += full.points(j, 2) >= 0.42 && full.points(j, 2) <= 0.50;
    CHECK(expected > 0);
    CHECK(expected < full.size() / 2);
    CHECK(T.size() == expected);
    for (int j = 0; j < T.size(); ++j) {
      CHECK(T.points(j, 2) >= 0.42);
      CHECK(T.points(j, 2) <= 0.50);
    }
    check_unit_finite_normals(T);
  }
  SUBCASE("nonsense options are input errors") {
    DepthOptions o;
    o.stride = 0;
    CHECK(contains(input_error_of([&] { depth_to_target(d, cam, o, "plane"); }), "stride"));
    o = {};
    o.roi[2] = W + 1, o.roi[3] = 5;
    CHECK(contains(input_error_of([&] { depth_to_target(d, cam, o, "plane"); }), "roi"));
    o = {};
    o.min_depth = 1, o.max_depth = 0.5;
    CHECK(contains(input_error_of([&] { depth_to_target(d, cam, o, "plane"); }), "depth range"));
  }
}

TEST_CASE("depth: bad PNG files are input errors") {
  const std::string dir = test::temp_dir();
  const std::vector<int> gray(40 * 30, 1000);

  write_png(dir + "/eight.png", 40, 30, 8, PNG_COLOR_TYPE_GRAY, std::vector<int>(40 * 30, 100));
  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/eight.png"); }), "8-bit"));

  write_png(dir + "/rgb.png", 40, 30, 16, PNG_COLOR_TYPE_RGB, std::vector<int>(40 * 30 * 3, 1000));
  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/rgb.png"); }), "RGB"));

  test::write_file(dir + "/text.png", "this is not an image\n");
  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/text.png"); }), "not a PNG"));

  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/missing.png"); }), "missing.png"));

  // A real 16-bit PNG, cut short or with a flipped byte in its image data: an error, not a crash.
  const Camera cam = small_camera();
  write_depth_png(dir + "/good.png", render(cam, plane(cam, kTilt, Vec3(0, 0, 0.45))));
  const std::string bytes = test::read_file(dir + "/good.png");
  REQUIRE(bytes.size() > 200);
  test::write_file(dir + "/cut.png", bytes.substr(0, bytes.size() / 2));
  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/cut.png"); }), "corrupt"));
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(~flipped[bytes.size() / 2]);
  test::write_file(dir + "/flipped.png", flipped);
  CHECK(contains(input_error_of([&] { read_depth_png(dir + "/flipped.png"); }), "corrupt"));
}

TEST_CASE("depth: camera.json is read and checked key by key") {
  const std::string dir = test::temp_dir(), path = dir + "/camera.json";
  const std::string good = R"("width": 640, "height": 480, "fx": 525.0, "fy": 524.0, "cx": 319.5, "cy": 239.5)";

  test::write_file(path, "{" + good + R"(, "depth_scale": 0.001, "depth_unit": "mm"})");
  const Camera c = read_camera(path);
  CHECK(c.width == 640);
  CHECK(c.height == 480);
  CHECK(c.fx == 525.0);
  CHECK(c.fy == 524.0);
  CHECK(c.cx == 319.5);
  CHECK(c.cy == 239.5);
  CHECK(c.depth_scale == 0.001);

  // Each broken file and the word its error must contain.
  const std::vector<std::pair<std::string, std::string>> broken = {
      {R"({"width": 640, "height": 480, "fy": 525, "cx": 1, "cy": 1, "depth_scale": 0.001})", "fx"},
      {R"({"width": 640, "height": 480, "fx": 525, "fy": "abc", "cx": 1, "cy": 1, "depth_scale": 0.001})", "fy"},
      {"{" + good + "}", "depth_scale"},
      {"{" + good + R"(, "depth_scale": 0})", "depth_scale"},
      {R"({"width": 0, "height": 480, "fx": 525, "fy": 525, "cx": 1, "cy": 1, "depth_scale": 0.001})", "width"},
      {R"({"width": 640.5, "height": 480, "fx": 525, "fy": 525, "cx": 1, "cy": 1, "depth_scale": 0.001})", "width"},
      {R"({"width": 640, "height": 480, "fx": -5, "fy": 525, "cx": 1, "cy": 1, "depth_scale": 0.001})", "fx"},
      {"{" + good, "JSON"},
      {"[1, 2, 3]", "object"},
  };
  for (const auto& [text, word] : broken) {
    CAPTURE(text);
    test::write_file(path, text);
    CHECK(contains(input_error_of([&] { read_camera(path); }), word));
  }
  CHECK(contains(input_error_of([&] { read_camera(dir + "/absent.json"); }), "absent.json"));
}

TEST_CASE("depth: images without usable depth or of the wrong size are input errors") {
  const Camera cam = small_camera();
  const DepthImage zero = render(cam, [](int, int) { return 0.0; });
  CHECK(contains(input_error_of([&] { depth_to_target(zero, cam, {}, "zero.png"); }), "no valid depth"));

  const DepthImage d = render(cam, plane(cam, kTilt, Vec3(0, 0, 0.45)));
  DepthOptions too_far;
  too_far.min_depth = 5;
  CHECK(contains(input_error_of([&] { depth_to_target(d, cam, too_far, "far.png"); }), "no valid depth"));

  Camera vga = cam;
  vga.width = 640, vga.height = 480;
  const std::string e = input_error_of([&] { depth_to_target(d, vga, {}, "small.png"); });
  CHECK(contains(e, "small.png"));
  CHECK(contains(e, "40x30"));
}

TEST_CASE("depth: the point at a pixel is the nearest valid one, NaN outside") {
  const Camera cam = small_camera();
  const auto flat = plane(cam, kTilt, Vec3(0, 0, 0.45));
  auto in_hole = [](int u, int v) { return u >= 15 && u < 20 && v >= 10 && v < 15; };
  const DepthImage d = render(cam, [&](int u, int v) { return in_hole(u, v) ? 0.0 : flat(u, v); });
  const Target T = depth_to_target(d, cam, {}, "holed plane");
  auto point_of = [&](int u, int v) {  // T's point for pixel (u, v), above the hole's rows
    REQUIRE(v < 10);
    return Vec3(T.points.row(v * cam.width + u).transpose());
  };

  CHECK((depth_pixel_point(d, cam, 3, 4) - point_of(3, 4)).norm() == 0);
  CHECK((depth_pixel_point(d, cam, 3.4, 3.6) - point_of(3, 4)).norm() == 0);  // rounded
  CHECK((depth_pixel_point(d, cam, -0.5, -0.5) - point_of(0, 0)).norm() == 0);  // on the image's edge

  // The hole's centre (17, 12) is 3 pixels from valid data; ties go to the first in raster order.
  CHECK((depth_pixel_point(d, cam, 17, 12, 3) - point_of(17, 9)).norm() == 0);
  CHECK(depth_pixel_point(d, cam, 17, 12, 2).array().isNaN().all());

  for (const auto& [u, v] : std::vector<std::pair<double, double>>{
           {-1, 5}, {5, -0.6}, {cam.width - 0.4, 5}, {5, cam.height + 10.0}, {NAN, 5}})
    CHECK(depth_pixel_point(d, cam, u, v).array().isNaN().all());
}

TEST_CASE("depth: --depth-smooth denoises the points and normals by a plane over a few pixels, not across a depth edge") {
  // A 160 x 120 window of a Kinect-like camera (fx 525) looking at a plane tilted 30 degrees
  // about the image's vertical, 0.7 m away, with a step 5 cm nearer on the right quarter (a chin
  // over the neck), seen through 1.3 mm of Gaussian depth noise per pixel and quantised to 1 mm.
  Camera cam;
  cam.fx = cam.fy = 525, cam.cx = 79.5, cam.cy = 59.5, cam.width = 160, cam.height = 120;
  const double tilt = std::tan(M_PI / 6);
  auto depth = [&](double u) {  // the true depth along the row through pixel column u: the plane z = 0.7 + tilt x
    const double z0 = u >= 120 ? 0.65 : 0.7;
    // x = (u - cx) z / fx on the plane z = z0 + tilt x: z = z0 / (1 - tilt (u - cx) / fx)
    return z0 / (1 - tilt * (u - cam.cx) / cam.fx);
  };
  DepthImage clean, noisy;
  clean.width = noisy.width = cam.width, clean.height = noisy.height = cam.height;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.0013);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double z = depth(u);
      clean.z.push_back(static_cast<uint16_t>(std::lround(z * 1000)));
      noisy.z.push_back(static_cast<uint16_t>(std::lround((z + noise(rng)) * 1000)));
    }
  const Vec3 n_true = Vec3(-tilt, 0, 1).normalized() * -1.0;  // toward the camera (-z)
  DepthOptions opt, smoothing;
  smoothing.smooth = 3;
  const Target raw = depth_to_target(noisy, cam, opt, "noisy");
  const Target smooth = depth_to_target(noisy, cam, smoothing, "noisy");
  REQUIRE(smooth.size() == raw.size());
  CHECK(smooth.on_border == raw.on_border);
  // Away from the image's edge and from the step: the distance from the true plane and the
  // angle of the normals, before and after.
  double d_raw = 0, d_smooth = 0, a_raw = 0, a_smooth = 0;
  int n = 0, j = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u, ++j) {
      if (u < 8 || u >= cam.width - 8 || v < 8 || v >= cam.height - 8 || std::abs(u - 119.5) < 8) continue;
      const double z = depth(u);
      const Vec3 p((u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z);
      const Vec3 n_at = Vec3(-tilt, 0, 1).normalized();
      d_raw += std::abs((raw.points.row(j).transpose() - p).dot(n_at));
      d_smooth += std::abs((smooth.points.row(j).transpose() - p).dot(n_at));
      a_raw += std::acos(std::min(1.0, std::abs(raw.normals.row(j).dot(n_true))));
      a_smooth += std::acos(std::min(1.0, std::abs(smooth.normals.row(j).dot(n_true))));
      CHECK(smooth.normals.row(j).dot(-smooth.points.row(j).normalized()) > 0);  // toward the camera
      ++n;
    }
  d_raw /= n, d_smooth /= n, a_raw /= n, a_smooth /= n;
  MESSAGE("off the plane " << 1000 * d_raw << " -> " << 1000 * d_smooth << " mm; normals off by " << a_raw * 180 / M_PI
                           << " -> " << a_smooth * 180 / M_PI << " degrees");
  // Measured: 0.93 -> 0.13 mm off the plane, normals 35 -> 4.2 degrees off.
  CHECK(d_smooth < 0.3 * d_raw);
  CHECK(a_smooth < 0.2 * a_raw);
  CHECK(a_smooth * 180 / M_PI < 6);
  // Next to the step, on either side, each point stays on its own side's plane: nothing is
  // averaged across the 5 cm edge.
  j = 0;
  double worst = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u, ++j)
      if (v >= 8 && v < cam.height - 8 && std::abs(u - 119.5) < 4)
        worst = std::max(worst, std::abs(smooth.points(j, 2) - depth(u)));
  CHECK(worst < 0.004);
  // A noiseless plane stays where it is, to the 1 mm quantisation's mean.
  const Target flat = depth_to_target(clean, cam, smoothing, "clean");
  double d_flat = 0;
  j = 0, n = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u, ++j) {
      if (u < 8 || u >= cam.width - 8 || v < 8 || v >= cam.height - 8 || std::abs(u - 119.5) < 8) continue;
      d_flat += std::abs(flat.points(j, 2) - depth(u)), ++n;
    }
  CHECK(d_flat / n < 0.0004);
}

TEST_CASE("depth: a base point moves along its own ray onto the denoised surface") {
  // A plane 0.7 m away, tilted 30 degrees, through 1.3 mm of depth noise per pixel quantised to
  // 1 mm (as above); base points at pixels, each with its own pixel's noisy depth.
  Camera cam;
  cam.fx = cam.fy = 525, cam.cx = 79.5, cam.cy = 59.5, cam.width = 160, cam.height = 120;
  const Vec3 n = Vec3(-std::tan(M_PI / 6), 0, 1).normalized();
  const Vec3 p0(0, 0, 0.7);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.0013);
  const auto truth = plane(cam, n, p0);
  DepthImage image;
  image.width = cam.width, image.height = cam.height;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) image.z.push_back(static_cast<uint16_t>(std::lround((truth(u, v) + noise(rng)) * 1000)));
  DepthOptions smoothing;
  smoothing.smooth = 2;
  const Target T = depth_to_target(image, cam, smoothing, "noisy");
  double before = 0, after = 0;
  int count = 0;
  for (int v = 20; v < 100; v += 9)
    for (int u = 20; u < 140; u += 11, ++count) {
      const Vec3 b = depth_pixel_point(image, cam, u, v);
      Points moved = b.transpose();
      onto_depth_surface(T, cam, moved);
      const Vec3 s = moved.row(0).transpose();
      CHECK((s / s.z() - b / b.z()).norm() < 1e-12);  // on its own ray: the same pixel
      before += std::abs(n.dot(b - p0)), after += std::abs(n.dot(s - p0));
    }
  before /= count, after /= count;
  MESSAGE("base points off the plane: " << 1000 * before << " -> " << 1000 * after << " mm");
  CHECK(after < 0.4 * before);
  // Nothing of T near its ray (off the image's side), or no point at all: as it was.
  Points odd(2, 3);
  odd.row(0) << 1.0, 0.0, 0.7;
  odd.row(1).setConstant(std::numeric_limits<double>::quiet_NaN());
  const Points before_odd = odd;
  onto_depth_surface(T, cam, odd);
  CHECK(odd.row(0) == before_odd.row(0));
  CHECK_FALSE(odd.row(1).allFinite());
}
