// `mimic sequence`: a depth video of B in, A performing the same out. A synthetic performance
// with a known answer (each frame F plus an exact displacement, seen through a moving head),
// the glb read back, bad input, the frame lists and the temporal filter, and the shared video.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "helpers.hpp"
#include "png_writer.hpp"
#include "mimic/depth/depth.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/eval/metrics.hpp"
#include "mimic/video/sequence.hpp"
#include "mimic/geometry/crossings.hpp"

using namespace mimic;

namespace fs = std::filesystem;

namespace {

using test::contains;
using test::frame_obj;
using test::run_mimic;
using test::write_file;

// ---- a synthetic performance ------------------------------------------------------------

// A face-like height field in a head frame like ICT's (metres, +y up, +z out of the face): a
// dome 20 x 24 cm with a nose and two eye sockets, a 67 x 81 grid (5427 vertices). Its edges
// are 3 mm, as the shared faces' are: the transfer's low-pass is measured in F's edges.
// The base points are named as a detector's, so that the head pose starts from the nose and
// the eye corners as on a real face, and the mouth points move with the expression.
struct Face {
  Mesh F;
  std::vector<std::string> names;
  std::vector<int> vertex;
};

constexpr int kNx = 67, kNy = 81;
constexpr double kStep = 0.003;

int vertex_at(double x, double y) {
  const int ix = static_cast<int>(std::lround((x + 0.1) / kStep)), iy = static_cast<int>(std::lround((y + 0.12) / kStep));
  return iy * kNx + ix;
}

Face make_face() {
  TriMesh m = test::grid(kNx, kNy, kStep).openmesh();
  auto g = [](double x, double y, double s) { return std::exp(-(x * x + y * y) / (2 * s * s)); };
  for (auto vh : m.vertices()) {
    auto& p = m.point(vh);
    const double x = p[0] - 0.1, y = p[1] - 0.12;
    const double dome = 0.05 * (1 - (x / 0.13) * (x / 0.13) - (y / 0.16) * (y / 0.16));
    const double nose = 0.022 * std::exp(-x * x / (2 * 0.012 * 0.012) - (y - 0.01) * (y - 0.01) / (2 * 0.025 * 0.025));
    const double eyes = -0.008 * (g(x - 0.035, y - 0.035, 0.012) + g(x + 0.035, y - 0.035, 0.012));
    p = TriMesh::Point(x, y, dome + nose + eyes);
  }
  Face f{Mesh(std::move(m)), {}, {}};
  const std::vector<std::pair<std::string, std::pair<double, double>>> points = {
      {"nose_tip", {0, 0.01}},
      {"nose_bridge", {0, 0.04}},
      {"R_eye_outer_corner", {-0.055, 0.035}},
      {"R_eye_inner_corner", {-0.02, 0.035}},
      {"L_eye_inner_corner", {0.02, 0.035}},
      {"L_eye_outer_corner", {0.055, 0.035}},
      {"R_cheek", {-0.06, -0.02}},
      {"L_cheek", {0.06, -0.02}},
      {"mouth_right_corner", {-0.03, -0.05}},
      {"mouth_left_corner", {0.03, -0.05}},
      {"upper_lip", {0, -0.035}},
      {"lower_lip", {0, -0.065}},
      {"chin", {0, -0.095}},
  };
  for (const auto& [name, xy] : points) f.names.push_back(name), f.vertex.push_back(vertex_at(xy.first, xy.second));
  return f;
}

int base_id(const Face& f, const std::string& name) {
  return static_cast<int>(std::find(f.names.begin(), f.names.end(), name) - f.names.begin());
}

// A small depth camera (mm units, as the shared videos' and most real ones) about 0.6 m from
// the face: the face covers some 90 x 110 pixels, 2.2 mm apart.
Camera make_camera(int width = 140, int height = 150) {
  Camera c;
  c.width = width, c.height = height;
  c.fx = c.fy = 250;
  c.cx = (width - 1) / 2.0, c.cy = (height - 1) / 2.0;
  c.depth_scale = 0.001;
  return c;
}

void write_camera(const std::string& path, const Camera& c) {
  write_file(path, "{\"width\": " + std::to_string(c.width) + ", \"height\": " + std::to_string(c.height) +
                       ", \"fx\": " + std::to_string(c.fx) + ", \"fy\": " + std::to_string(c.fy) +
                       ", \"cx\": " + std::to_string(c.cx) + ", \"cy\": " + std::to_string(c.cy) +
                       ", \"depth_scale\": " + std::to_string(c.depth_scale) + "}\n");
}

// Depth of the triangles `faces` at `P` (camera frame) in the camera's units, 0 where no
// triangle is seen: the nearest triangle at each pixel centre. 1/z is affine over a planar
// triangle's image, so interpolating it is exact.
std::vector<int> render_depth(const Camera& cam, const Triangles& faces, const Points& P) {
  std::vector<double> z(static_cast<size_t>(cam.width) * cam.height, std::numeric_limits<double>::infinity());
  for (int f = 0; f < faces.rows(); ++f) {
    double u[3], v[3], iz[3];
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = P.row(faces(f, i)).transpose();
      u[i] = cam.fx * p.x() / p.z() + cam.cx, v[i] = cam.fy * p.y() / p.z() + cam.cy, iz[i] = 1.0 / p.z();
    }
    const double area = (u[1] - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (v[1] - v[0]);
    if (std::abs(area) < 1e-12) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({u[0], u[1], u[2]})))),
              u1 = std::min(cam.width - 1, static_cast<int>(std::floor(std::max({u[0], u[1], u[2]})))),
              v0 = std::max(0, static_cast<int>(std::ceil(std::min({v[0], v[1], v[2]})))),
              v1 = std::min(cam.height - 1, static_cast<int>(std::floor(std::max({v[0], v[1], v[2]}))));
    for (int y = v0; y <= v1; ++y)
      for (int x = u0; x <= u1; ++x) {
        const double b1 = ((x - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (y - v[0])) / area;
        const double b2 = ((u[1] - u[0]) * (y - v[0]) - (x - u[0]) * (v[1] - v[0])) / area;
        const double b0 = 1 - b1 - b2;
        if (b0 < -1e-9 || b1 < -1e-9 || b2 < -1e-9) continue;
        double& d = z[static_cast<size_t>(y) * cam.width + x];
        d = std::min(d, 1.0 / (b0 * iz[0] + b1 * iz[1] + b2 * iz[2]));
      }
  }
  std::vector<int> out(z.size(), 0);
  for (size_t i = 0; i < z.size(); ++i)
    if (std::isfinite(z[i])) out[i] = static_cast<int>(std::lround(z[i] / cam.depth_scale));
  return out;
}

// What a synthetic run needs and the answer it should give.
struct Synthetic {
  std::string dir;
  Face face;                    // F as mimic reads it back from dir/F.obj
  Camera cam;
  std::vector<Points> offsets;  // per frame: the true displacement of each vertex from F
  std::string args;             // sequence's inputs (without -o and the run's options)
};

struct SyntheticOptions {
  int frames = 20;
  int hole_frame = -1;     // a patch of zeros over the moving region in this frame's depth
  int missing_frame = -1;  // upper_lip NaN, lower_lip and R_eye_outer_corner visible 0 in this frame
  int lead = 0;            // frames of rest before the performance starts
  double base_noise = 0;   // metres: Gaussian noise on each base point's coordinates, fresh per frame
};

constexpr double kAmplitude = 0.008;  // the bump's peak displacement, metres

// The expression's weight at frame k: neutral at frames 0-1, rising over 2-6 (a quarter of a
// second at 25 fps, as fast as a mouth opens in speech), held over 7-13, falling over 14-18,
// neutral from 19 on.
double expression(int k) {
  auto smooth = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  return std::min(smooth((k - 1) / 6.0), smooth((19 - k) / 6.0));
}

// Writes F, its base points, camera.json and, per frame k, depth/frame_%04d.png and
// base/frame_%04d.txt. Frame k is F plus expression(k) times a smooth bump over the mouth, 8 mm
// at its centre and 25 mm across (sigma), out of the face and a little down as a dropping jaw
// pushes the lips; seen through a head that turns by up to 4 degrees and moves by up to 5 mm
// over the frames. The base points are the true 3D points of their vertices.
Synthetic make_synthetic(const SyntheticOptions& o) {
  Synthetic s;
  s.dir = test::temp_dir();
  s.cam = make_camera();
  const Face made = make_face();
  {
    OutputBatch b;
    b.mesh(s.dir + "/F.obj", made.F, made.F.positions());
    b.commit();
  }
  s.face = made;
  s.face.F = read_mesh(s.dir + "/F.obj");  // the F mimic reads, to the digit
  const Points P = s.face.F.positions();
  const Triangles faces = s.face.F.faces();
  std::string ref;
  for (size_t l = 0; l < s.face.vertex.size(); ++l) {
    const int v = s.face.vertex[l];
    char line[160];
    std::snprintf(line, sizeof line, "%zu %s %d %.9g %.9g %.9g\n", l, s.face.names[l].c_str(), v, P(v, 0), P(v, 1), P(v, 2));
    ref += line;
  }
  write_file(s.dir + "/F_base.txt", ref);
  write_camera(s.dir + "/camera.json", s.cam);
  fs::create_directories(s.dir + "/depth");
  fs::create_directories(s.dir + "/base");

  const Vec3 dir = Vec3(0, -0.35, 1).normalized();
  const int N = o.frames;
  const int mouth = vertex_at(0, -0.05);
  std::mt19937 rng(2026);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int k = 0; k < N; ++k) {
    const double phase = static_cast<double>(k) / (N - 1);
    const double a = kAmplitude * expression(k - o.lead);
    Points d = Points::Zero(P.rows(), 3);
    for (int v = 0; v < P.rows(); ++v) {
      const double dx = P(v, 0), dy = P(v, 1) + 0.05;
      d.row(v) = a * std::exp(-(dx * dx + dy * dy) / (2 * 0.025 * 0.025)) * dir.transpose();
    }
    s.offsets.push_back(d);
    // camera <- head: the turn, then the flip from +y up, +z out to the camera's +y down, +z forward.
    const double yaw = 4 * M_PI / 180 * std::sin(2 * M_PI * phase), pitch = 2 * M_PI / 180 * std::sin(M_PI * phase);
    const Eigen::Matrix3d R = Eigen::Vector3d(1, -1, -1).asDiagonal() *
                              (Eigen::AngleAxisd(yaw, Vec3::UnitY()) * Eigen::AngleAxisd(pitch, Vec3::UnitX())).toRotationMatrix();
    const Vec3 t(0.005 * std::sin(2 * M_PI * phase), -0.003 * std::sin(M_PI * phase), 0.6 + 0.004 * std::sin(M_PI * phase));
    Points C = P + d;
    for (int v = 0; v < C.rows(); ++v) C.row(v) = (R * C.row(v).transpose() + t).transpose();

    std::vector<int> depth = render_depth(s.cam, faces, C);
    if (k == o.hole_frame) {
      // A patch of 9 x 9 pixels (about 2 cm) with no data, centred on the bump.
      const Vec3 c = C.row(mouth).transpose();
      const int cu = static_cast<int>(std::lround(s.cam.fx * c.x() / c.z() + s.cam.cx)),
                cv = static_cast<int>(std::lround(s.cam.fy * c.y() / c.z() + s.cam.cy));
      for (int y = cv - 4; y <= cv + 4; ++y)
        for (int x = cu - 4; x <= cu + 4; ++x) depth[static_cast<size_t>(y) * s.cam.width + x] = 0;
    }
    char name[64];
    std::snprintf(name, sizeof name, "/depth/frame_%04d.png", k);
    test::write_png(s.dir + name, s.cam.width, s.cam.height, 16, PNG_COLOR_TYPE_GRAY, depth);

    std::string base;
    for (size_t l = 0; l < s.face.vertex.size(); ++l) {
      const Vec3 x = C.row(s.face.vertex[l]).transpose() + o.base_noise * Vec3(noise(rng), noise(rng), noise(rng));
      const std::string& n = s.face.names[l];
      char line[200];
      if (k == o.missing_frame && n == "upper_lip")
        std::snprintf(line, sizeof line, "%zu %s %d 1 nan nan nan\n", l, n.c_str(), s.face.vertex[l]);
      else
        std::snprintf(line, sizeof line, "%zu %s %d %d %.9g %.9g %.9g\n", l, n.c_str(), s.face.vertex[l],
                      k == o.missing_frame && (n == "lower_lip" || n == "R_eye_outer_corner") ? 0 : 1, x.x(), x.y(), x.z());
      base += line;
    }
    std::snprintf(name, sizeof name, "/base/frame_%04d.txt", k);
    write_file(s.dir + name, base);
  }
  s.args = "-q sequence -r " + s.dir + "/F.obj --base-ref " + s.dir + "/F_base.txt --camera " + s.dir +
           "/camera.json --frames '" + s.dir + "/depth/frame_%04d.png' --base-target '" + s.dir + "/base/frame_%04d.txt'";
  return s;
}

// The synthetic performance of the first two tests, run once per process with --obj --fps 25.
constexpr int kFrames = 20, kHoleFrame = 10, kMissingFrame = 12;
struct SyntheticRun {
  Synthetic s;
  test::RunResult r;
  std::string out;
};
SyntheticRun run_synthetic(bool shocks) {
  SyntheticRun x;
  SyntheticOptions o;
  o.frames = kFrames;
  if (shocks) o.hole_frame = kHoleFrame, o.missing_frame = kMissingFrame;
  x.s = make_synthetic(o);
  x.out = x.s.dir + "/out";
  x.r = run_mimic(x.s.args + " --obj --fps 25 -o " + x.out);
  return x;
}
const SyntheticRun& synthetic_run() {
  static const SyntheticRun run = run_synthetic(true);
  return run;
}

// Every file under `dir` (hidden ones too); none if it does not exist.
std::vector<std::string> files_under(const std::string& dir) {
  std::vector<std::string> out;
  if (fs::exists(dir))
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (!e.is_directory()) out.push_back(e.path().string());
  return out;
}

// A run on bad input: exit 2, one line naming `needle`, and nothing at all in `out`.
void expect_rejected(const std::string& args, const std::string& needle, const std::string& out) {
  CAPTURE(args);
  const auto r = run_mimic(args);
  CAPTURE(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, needle));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  const auto left = files_under(out);
  CHECK_MESSAGE(left.empty(), left.size() << " file(s) left in " << out << ", e.g. " << (left.empty() ? "" : left[0]));
}

}  // namespace

TEST_CASE("sequence: a synthetic performance through a moving head is recovered frame by frame") {
  const SyntheticRun& run = synthetic_run();
  CAPTURE(run.r.out);
  REQUIRE(run.r.code == 0);
  const Points P = run.s.face.F.positions();
  const nlohmann::json report = nlohmann::json::parse(test::read_file(run.out + "/sequence.json"));
  REQUIRE(report["frames"].size() == kFrames);

  // Per frame: the mean error on the vertices the truth moves more than 1 mm (the issue's
  // moving vertices), what doing nothing leaves there, and the mean error on the others.
  std::vector<double> moving(kFrames, 0), nothing(kFrames, 0), still(kFrames, 0);
  std::vector<int> n_moving(kFrames, 0);
  for (int k = 0; k < kFrames; ++k) {
    const Points got = read_mesh(frame_obj(run.out, k)).positions() - P;
    const Eigen::VectorXd truth = run.s.offsets[k].rowwise().norm(), err = (got - run.s.offsets[k]).rowwise().norm();
    int n_still = 0;
    for (int v = 0; v < P.rows(); ++v)
      if (truth[v] > 0.001) moving[k] += err[v], nothing[k] += truth[v], ++n_moving[k];
      else still[k] += err[v], ++n_still;
    if (n_moving[k] > 0) moving[k] /= n_moving[k], nothing[k] /= n_moving[k];
    still[k] /= n_still;
    MESSAGE("frame " << k << ": " << n_moving[k] << " moving vertices, error " << 1000 * moving[k] << " mm against "
                     << 1000 * nothing[k] << " mm doing nothing; the others " << 1000 * still[k] << " mm");
  }
  for (int k = 0; k < kFrames; ++k) {
    CAPTURE(k);
    // The head turns by up to 4 degrees, 7 mm at the face's edge: a pose lost or not followed
    // shows here. Measured: at most 0.54 mm, from the head pose's filter lagging the turn
    // (0.2 mm with the filters off).
    CHECK(still[k] < 0.0008);
    // From the third frame of the rise on (frame 5) the face is well under way. The first two
    // are left out: the temporal filters make the face arrive late, and there the error is at
    // the do-nothing level (measured 1.03 and 0.90 of it; 0.47 and 0.37 with the filters off).
    // Measured from frame 5 on: at most 0.74 of doing nothing.
    if (k >= 5 && n_moving[k] >= 50) CHECK(moving[k] < 0.85 * nothing[k]);
    // Held (from frame 8, a frame after it is reached), the expression is there. Measured:
    // 0.39-0.46 of doing nothing (the fits' smoothness leaves about 1 mm).
    if (k >= 8 && k <= 13) CHECK(moving[k] < 0.6 * nothing[k]);
  }
  // The hole and the lost base points are one-frame shocks: the face must not jump on them.
  // Against the same performance without them, the mean gap on the moving vertices from the
  // hole on. Measured: at most 0.024 mm (at the lost base points). Pulling a lost base point
  // to its neutral place instead of holding it makes 0.44 mm.
  const SyntheticRun clean = run_synthetic(false);
  REQUIRE(clean.r.code == 0);
  for (int k = kHoleFrame; k < kFrames; ++k) {
    CAPTURE(k);
    const Points gap = read_mesh(frame_obj(run.out, k)).positions() - read_mesh(frame_obj(clean.out, k)).positions();
    const Eigen::VectorXd truth = run.s.offsets[k].rowwise().norm(), g = gap.rowwise().norm();
    double sum = 0;
    for (int v = 0; v < P.rows(); ++v)
      if (truth[v] > 0.001) sum += g[v];
    if (n_moving[k] > 0) CHECK(sum / n_moving[k] < 0.0001);
  }
  // The hole is there: about 80 pixels fewer than in the same frame without it.
  const nlohmann::json clean_report = nlohmann::json::parse(test::read_file(clean.out + "/sequence.json"));
  CHECK(report["frames"][kHoleFrame]["target_points"].get<int>() <
        clean_report["frames"][kHoleFrame]["target_points"].get<int>() - 60);

  // The frame with base points missing names them, and no other frame misses any.
  const Face& f = run.s.face;
  std::vector<int> dropped = {base_id(f, "upper_lip"), base_id(f, "lower_lip"), base_id(f, "R_eye_outer_corner")};
  std::sort(dropped.begin(), dropped.end());
  for (int k = 0; k < kFrames; ++k) {
    CAPTURE(k);
    const auto missing = report["frames"][k]["base_missing"].get<std::vector<int>>();
    if (k == kMissingFrame) CHECK(missing == dropped);
    else CHECK(missing.empty());
  }
}

TEST_CASE("sequence: base points seen in the frames at rest next to the neutral one are averaged, not one frame's noise") {
  // A detector's base points: 2 mm of fresh noise on each coordinate in every frame. The
  // performer holds still for the first 10 frames (the expression starts rising after frame 9).
  SyntheticOptions o;
  o.frames = 28, o.lead = 8, o.base_noise = 0.002;
  const Synthetic s = make_synthetic(o);
  const std::string out = s.dir + "/out", single = s.dir + "/single";
  const auto r = run_mimic(s.args + " --obj --fps 25 -o " + out);
  const auto r0 = run_mimic(s.args + " --obj --fps 25 --rest-seconds 0 -o " + single);
  CAPTURE(r.out);
  CAPTURE(r0.out);
  REQUIRE(r.code == 0);
  REQUIRE(r0.code == 0);

  // The frames found at rest: those before the rise, and none once the mouth has moved by
  // 2 mm (frame 11 on). Frame 10 moves by 0.6 mm at most and may go either way.
  const auto rest = nlohmann::json::parse(test::read_file(out + "/sequence.json"))["neutral_fit"]["rest_frames"].get<std::vector<int>>();
  CAPTURE(nlohmann::json(rest).dump());
  for (int k = 1; k <= 9; ++k) CHECK(std::count(rest.begin(), rest.end(), k) == 1);
  CHECK(std::none_of(rest.begin(), rest.end(), [](int k) { return k >= 11; }));
  CHECK(nlohmann::json::parse(test::read_file(single + "/sequence.json"))["neutral_fit"]["rest_frames"].empty());

  // The mean error over all vertices, in the frames at rest after the neutral one and over
  // the whole performance, with the rest averaged and with the neutral frame's base points
  // alone. Alone, the neutral frame's noise is in every frame's motion: the face twitches
  // where nothing moves. (On the moving vertices of a few held frames the two differ less than
  // one noise draw does, so the test looks where every frame counts.)
  const Points P = s.face.F.positions();
  auto mean_error = [&](const std::string& dir, int from, int to) {
    double sum = 0;
    for (int k = from; k <= to; ++k)
      sum += (read_mesh(frame_obj(dir, k)).positions() - P - s.offsets[k]).rowwise().norm().mean();
    return sum / (to - from + 1);
  };
  const double rest_averaged = mean_error(out, 1, 9), rest_alone = mean_error(single, 1, 9);
  const double all_averaged = mean_error(out, 0, o.frames - 1), all_alone = mean_error(single, 0, o.frames - 1);
  MESSAGE("at rest: " << 1000 * rest_averaged << " mm averaged, " << 1000 * rest_alone << " mm alone; all frames: "
                      << 1000 * all_averaged << " against " << 1000 * all_alone << " mm");
  // Measured: 0.43 against 0.87 mm at rest, 0.74 against 0.98 over all frames.
  CHECK(rest_averaged < 0.67 * rest_alone);
  CHECK(all_averaged < 0.9 * all_alone);
}

TEST_CASE("sequence: A rests where B rests, and a slow sneer is not taken for rest (shared video s07, 30 frames)") {
  const std::string seqs = mimic::test::shared_path("data/sequences");
  MIMIC_REQUIRE_SHARED(seqs);
  // s07: B rests for frames 0-9 (sequence.json's neutral_frames), then sneers, slowly: the
  // truth moves 600 vertices by a millimetre at frame 12, 3,000 at frame 16.
  const std::string dir = mimic::test::temp_dir(), out = dir + "/out";
  const auto r = run_mimic("-q " + mimic::test::shared_sequence_args(dir, 0, 30, "noisy", "s07_perform_A-id7_B-id5") +
                           " --obj -o " + out);
  REQUIRE(r.code == 0);
  const auto rest = nlohmann::json::parse(test::read_file(out + "/sequence.json"))["neutral_fit"]["rest_frames"].get<std::vector<int>>();
  CAPTURE(nlohmann::json(rest).dump());
  // Measured: frames 1-13. The test on the pixels as read took 1-29, the sneer's peak included,
  // and averaged its base points into the rest.
  for (int k = 1; k <= 9; ++k) CHECK(std::count(rest.begin(), rest.end(), k) == 1);
  CHECK(std::none_of(rest.begin(), rest.end(), [](int k) { return k >= 16; }));
  // The truth is F itself on frames 0-9. Measured: 0.12 mm on the mean over their vertices;
  // 0.40 before the frames' motion was taken from where their fit puts B at rest.
  const Points P = read_mesh(mimic::test::shared_path("data/sequences/s07_perform_A-id7_B-id5/A_neutral.obj")).positions();
  double sum = 0;
  for (int k = 0; k <= 9; ++k) sum += (read_mesh(frame_obj(out, k)).positions() - P).rowwise().norm().mean();
  MESSAGE("rest frames 0-9: " << 100 * sum << " mm from F on the mean");
  CHECK(sum / 10 < 0.0002);
  // A's closed lips are pressed into each other in F: frames 0.1 mm from F crossed there in
  // other pairs than F's, and the guard untangled 200-320 vertices of every rest frame and held
  // 212 back at frame 12. Crossings next to F's own are F's own (OwnCrossings): none is moved.
  const auto frames = nlohmann::json::parse(test::read_file(out + "/sequence.json"))["frames"];
  int untangled = 0, held = 0;
  for (const auto& f : frames) untangled += f["untangled"].get<int>(), held += f["held_back"].get<int>();
  CHECK(held == 0);
  CHECK(untangled < 100);
}

TEST_CASE("sequence: the glb reads back with F, every frame at its frame rate, and each frame equal to its OBJ") {
  const SyntheticRun& run = synthetic_run();
  CAPTURE(run.r.out);
  REQUIRE(run.r.code == 0);
  const GlbAnimation glb = read_glb_animation(run.out + "/A.glb");
  const Mesh& F = run.s.face.F;
  REQUIRE(glb.base.rows() == F.n_vertices());
  CHECK(glb.faces == F.faces());
  CHECK((glb.base - F.positions()).cwiseAbs().maxCoeff() < 1e-6);  // float32
  CHECK(glb.fps == 25.0);
  REQUIRE(glb.frames.size() == kFrames);
  for (int k = 0; k < kFrames; ++k) {
    CAPTURE(k);
    REQUIRE(glb.frames[k].rows() == F.n_vertices());
    CHECK((glb.frames[k] - read_mesh(frame_obj(run.out, k)).positions()).cwiseAbs().maxCoeff() < 1e-5);
  }
}

TEST_CASE("sequence: bad input gives one message naming the file, exit 2, and writes nothing") {
  SyntheticOptions o;
  o.frames = 4;
  const Synthetic s = make_synthetic(o);
  const std::string out = s.dir + "/out";
  // doctest runs the body afresh for each SUBCASE: each breaks one input of its own copy. The
  // bad file is frame 2, so the neutral fit and two frames (and their OBJs) have been done when
  // it is read.
  SUBCASE("a frame of another size") {
    const std::string f = s.dir + "/depth/frame_0002.png";
    const Camera small = make_camera(100, 90);
    test::write_png(f, small.width, small.height, 16, PNG_COLOR_TYPE_GRAY,
                    std::vector<int>(static_cast<size_t>(small.width) * small.height, 600));
    expect_rejected(s.args + " --obj -o " + out, f, out);
  }
  SUBCASE("a gap in the frame numbers") {
    fs::remove(s.dir + "/depth/frame_0002.png");
    expect_rejected(s.args + " --obj -o " + out, s.dir + "/depth/frame_0002.png", out);
  }
  SUBCASE("a base-point file with one point too few") {
    const std::string f = s.dir + "/base/frame_0002.txt";
    std::string text = test::read_file(f);
    text.erase(text.rfind('\n', text.size() - 2) + 1);
    write_file(f, text);
    expect_rejected(s.args + " --obj -o " + out, f, out);
  }
  SUBCASE("a neutral frame outside the sequence") {
    expect_rejected(s.args + " --neutral-frame 4 --obj -o " + out, "--neutral-frame", out);
  }
}

TEST_CASE("frames: a pattern's only expansion is its file name's %d or %0Nd, done without printf") {
  auto parsed = [](const std::string& text) {
    const auto p = parse_frame_pattern(text);
    REQUIRE(p.has_value());
    return *p;
  };
  FramePattern p = parsed("take%s/My%20take/frame_%04d.png");
  CHECK(p.folder == "take%s/My%20take");
  CHECK(p.head == "frame_");
  CHECK(p.tail == ".png");
  CHECK(p.width == 4);
  CHECK(p.name(7) == "take%s/My%20take/frame_0007.png");
  CHECK(p.name(123456) == "take%s/My%20take/frame_123456.png");
  long k = -1;
  CHECK(p.match("frame_0042.png", k));
  CHECK(k == 42);
  CHECK_FALSE(p.match("frame_042.png", k));  // another width
  CHECK_FALSE(p.match("frame_00x2.png", k));
  CHECK_FALSE(p.match("frame_.png", k));
  p = parsed("/d/%d.txt");
  CHECK(p.name(12) == "/d/12.txt");
  CHECK(parsed("f_%d").name(0) == "f_0");
  CHECK(parsed("/%03d.png").name(5) == "/005.png");
  CHECK_FALSE(parse_frame_pattern("take%s/frames.lst").has_value());  // no '%' in the file name: a file
  CHECK_FALSE(parse_frame_pattern("plain.txt").has_value());
  for (const char* bad : {"f_%s_d.png", "f_%%d.png", "f_%d_%d.png", "f_%4d.png", "f_%00d.png", "f_%0d.png", "f_%",
                          "f_%ld.png", "d/%n.png", "%s%s%s%s"}) {
    CAPTURE(bad);
    const std::string m = test::input_error_of([&] { parse_frame_pattern(bad); });
    CHECK(m.rfind(std::string(bad) + ": the file name", 0) == 0);
  }
  // Through list_frames: a folder whose name holds '%' is found as written.
  const std::string dir = test::temp_dir();
  fs::create_directories(dir + "/take%s");
  for (int i = 3; i < 5; ++i) test::write_file(dir + "/take%s/frame_000" + std::to_string(i) + ".png", "");
  CHECK(list_frames(dir + "/take%s/frame_%04d.png", ".png") ==
        std::vector<std::string>{dir + "/take%s/frame_0003.png", dir + "/take%s/frame_0004.png"});
  // A file whose name holds '%' and exists is that file (here a list of frames).
  test::write_file(dir + "/list%s.txt", "take%s/frame_0003.png\n");
  CHECK(list_frames(dir + "/list%s.txt", ".png") == std::vector<std::string>{dir + "/take%s/frame_0003.png"});
}

TEST_CASE("sequence: list_frames expands a pattern, a folder sorted by name, and a list file") {
  const std::string dir = test::temp_dir();
  auto touch = [](const std::string& path) {
    fs::create_directories(fs::path(path).parent_path());
    write_file(path, "");
  };
  SUBCASE("a printf pattern: every number between the lowest and the highest, in order") {
    for (const char* f : {"frame_0005.png", "frame_0003.png", "frame_0006.png", "frame_0004.png",
                          "frame_12.png", "frame_0007.txt", "other.png"})
      touch(dir + "/p/" + f);
    const std::vector<std::string> want = {dir + "/p/frame_0003.png", dir + "/p/frame_0004.png",
                                           dir + "/p/frame_0005.png", dir + "/p/frame_0006.png"};
    CHECK(list_frames(dir + "/p/frame_%04d.png", ".png") == want);
  }
  SUBCASE("a folder: its files of that extension, sorted by name") {
    for (const char* f : {"b.png", "a10.png", "a2.png", "notes.txt"}) touch(dir + "/f/" + f);
    const std::vector<std::string> want = {dir + "/f/a10.png", dir + "/f/a2.png", dir + "/f/b.png"};
    CHECK(list_frames(dir + "/f", ".png") == want);
    CHECK(list_frames(dir + "/f", ".txt") == std::vector<std::string>{dir + "/f/notes.txt"});
  }
  SUBCASE("a list file: relative paths from the list's folder, comments and blank lines skipped") {
    touch(dir + "/img/x.png");
    touch(dir + "/lists/y.png");
    touch(dir + "/abs.png");
    write_file(dir + "/lists/frames.lst", "# the frames\n../img/x.png\n\n  y.png  # the second\n" + dir + "/abs.png\n");
    const std::vector<std::string> got = list_frames(dir + "/lists/frames.lst", ".png");
    REQUIRE(got.size() == 3);
    CHECK(fs::equivalent(got[0], dir + "/img/x.png"));
    CHECK(fs::equivalent(got[1], dir + "/lists/y.png"));
    CHECK(got[2] == dir + "/abs.png");
    write_file(dir + "/lists/bad.lst", "y.png\nz.png\n");
    CHECK(contains(test::input_error_of([&] { list_frames(dir + "/lists/bad.lst", ".png"); }), "z.png"));
  }
}

TEST_CASE("sequence: the low-pass over time keeps a constant and speech, calms noise, and does not lag") {
  const double fps = 30;
  const std::vector<double> h = low_pass_taps(4.0, fps);
  const int m = static_cast<int>(h.size() / 2);
  CHECK(m == 6);
  // Filtered at frame t, with the signal as the tracker sees it (centred taps).
  auto at = [&](const std::function<double(int)>& x, int t) {
    double y = 0;
    for (int k = -m; k <= m; ++k) y += h[m + k] * x(t + k);
    return y;
  };
  CHECK(at([](int) { return 2.5; }, 0) == doctest::Approx(2.5).epsilon(1e-12));
  // A 2.5 Hz jaw oscillation comes through nearly whole and on time (a causal filter of the
  // same calm would delay it by a few frames); 10 Hz flicker does not.
  auto sine = [&](double hz) { return [=](int t) { return std::sin(2 * M_PI * hz * t / fps); }; };
  double peak = 0, peak_fast = 0, off = 0;
  for (int t = 0; t < 60; ++t) {
    peak = std::max(peak, at(sine(2.5), t));
    peak_fast = std::max(peak_fast, std::abs(at(sine(10), t)));
  }
  for (int t = 0; t < 60; ++t) off = std::max(off, std::abs(at(sine(2.5), t) - peak * sine(2.5)(t)));
  MESSAGE("gain at 2.5 Hz " << peak << ", at 10 Hz " << peak_fast << "; off the unfiltered shape " << off);
  CHECK(peak > 0.75);
  CHECK(off < 0.02);  // in phase: one frame late would be 0.5 off
  CHECK(peak_fast < 0.05);
  // Fresh noise per frame: the second difference (the jitter measure) shrinks many times.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> raw(300);
  for (double& v : raw) v = noise(rng);
  auto x = [&](int t) { return raw[std::clamp(t, 0, 299)]; };
  double j_raw = 0, j_out = 0;
  for (int t = 10; t < 290; ++t) {
    j_raw += std::abs(x(t + 1) - 2 * x(t) + x(t - 1));
    j_out += std::abs(at(x, t + 1) - 2 * at(x, t) + at(x, t - 1));
  }
  MESSAGE("jitter of white noise, filtered over raw: " << j_out / j_raw);
  CHECK(j_out / j_raw < 0.1);
  CHECK_THROWS_AS(low_pass_taps(0, fps), InputError);
}

TEST_CASE("sequence: the shared video's first 15 frames give a 15-frame glb with no new self-intersection") {
  const std::string seq = test::shared_path("data/sequences/s01_talk_A-id0_B-id1");
  MIMIC_REQUIRE_SHARED(seq);
  const std::string root = fs::canonical(seq).string(), dir = test::temp_dir();
  const int n = 15;
  std::string depth, base;
  for (int k = 0; k < n; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d", k);
    depth += root + "/depth/noisy/" + name + ".png\n";
    base += root + "/landmarks/noisy/" + name + ".txt\n";
  }
  write_file(dir + "/depth.lst", depth);
  write_file(dir + "/base.lst", base);
  const auto r = run_mimic("-q sequence -r " + root + "/A_neutral.obj --base-ref " + root + "/A_landmarks.txt --camera " +
                           root + "/camera.json --frames " + dir + "/depth.lst --base-target " + dir + "/base.lst -o " +
                           dir + "/out");
  CAPTURE(r.out);
  REQUIRE(r.code == 0);
  const GlbAnimation glb = read_glb_animation(dir + "/out/A.glb");
  CHECK(glb.fps == 30.0);
  REQUIRE(glb.frames.size() == n);
  // The depth is denoised and the depth flow runs by default, with its own low-pass over
  // time, at the fit's cut-off (4 Hz, 6 frames ahead) on the denoised depth.
  const nlohmann::json flow = nlohmann::json::parse(test::read_file(dir + "/out/sequence.json"))["per_frame"];
  CHECK(flow["depth_smooth_pixels"].get<int>() == 3);
  CHECK(flow["flow"]["nodes"].get<int>() > 100);
  CHECK(flow["flow"]["cutoff_hz"].get<double>() == 4.0);
  CHECK(flow["low_pass"]["look_ahead_frames"].get<int>() == 6);
  const Mesh F = read_mesh(root + "/A_neutral.obj");
  const OwnCrossings own(F.faces(), self_intersecting_pairs(F.faces(), F.positions()));
  for (int k = 0; k < n; ++k) {
    CAPTURE(k);
    int added = 0;
    for (const auto& p : self_intersecting_pairs(F.faces(), glb.frames[k])) added += !own.allows(p);
    CHECK(added == 0);
  }
}


TEST_CASE("sequence: DepthFlow finds a slide along the skin where the surface is curved, and adds none where it is flat") {
  // A surface sampled every 1 mm (a neutral view), and the same surface slid along itself by
  // 2 mm in x and 1 mm in y (a frame). The fit (R1) has not moved at all: point-to-plane sees
  // no motion across a slide. R0's vertices are every 3 mm, on the neutral view.
  auto surface = [](bool bumpy, const Vec3& shift) {
    Target T;
    const int n = 121;
    T.points.resize(n * n, 3), T.normals.resize(n * n, 3);
    for (int iy = 0; iy < n; ++iy)
      for (int ix = 0; ix < n; ++ix) {
        const double x = 0.001 * (ix - 60), y = 0.001 * (iy - 60);
        // Bumps 8 mm across, 3 mm high, 2 cm apart: the curvature of a brow ridge or a chin.
        const double s = 0.008, h = bumpy ? 0.003 : 0.0;
        double z = 0, zx = 0, zy = 0;
        for (int by = -2; by <= 2; ++by)
          for (int bx = -2; bx <= 2; ++bx) {
            const double dx = x - 0.02 * bx, dy = y - 0.02 * by, g = h * std::exp(-(dx * dx + dy * dy) / (2 * s * s));
            z += g, zx += -dx / (s * s) * g, zy += -dy / (s * s) * g;
          }
        const int j = iy * n + ix;
        T.points.row(j) = (Vec3(x, y, z) + shift).transpose();
        T.normals.row(j) = Vec3(-zx, -zy, 1).normalized().transpose();
      }
    T.build_index();
    return T;
  };
  const Vec3 slide(0.002, 0.001, 0);
  for (bool bumpy : {true, false}) {
    CAPTURE(bumpy);
    const Target neutral = surface(bumpy, Vec3::Zero()), frame = surface(bumpy, slide);
    std::vector<int> ids;
    for (int j = 0; j < neutral.size(); ++j)
      if (j % 3 == 0 && (j / 121) % 3 == 0) ids.push_back(j);
    Points R0(ids.size(), 3), normals(ids.size(), 3);
    for (size_t k = 0; k < ids.size(); ++k) R0.row(k) = neutral.points.row(ids[k]), normals.row(k) = neutral.normals.row(ids[k]);
    DepthFlowOptions o;
    o.spacing = 0.012;
    o.rounds = 10;
    o.prior = 0.001;  // weak, so that what is measured is what the depth shows, not the prior's pull
    const DepthFlow flow(R0, neutral, 0.005, o);
    REQUIRE(flow.nodes() > 20);
    const Points c = flow.correction(R0, normals, frame);
    // The mean over the vertices 2 cm or more from the border, and the slide's part along the
    // skin there.
    double err = 0, moved = 0, along = 0;
    int n = 0;
    for (int v = 0; v < R0.rows(); ++v) {
      if (R0.row(v).head<2>().cwiseAbs().maxCoeff() > 0.04) continue;
      const Vec3 nv = normals.row(v).transpose(), want = slide - slide.dot(nv) * nv;
      err += (c.row(v).transpose() - want).norm(), moved += c.row(v).norm(), along += want.norm(), ++n;
      CHECK(std::abs(c.row(v).dot(normals.row(v))) < 1e-9);  // along the skin only
    }
    err /= n, moved /= n, along /= n;
    MESSAGE(std::string(bumpy ? "bumpy" : "flat") << ": correction " << 1000 * moved << " mm, off the slide by " << 1000 * err
                                       << " mm of " << 1000 * along);
    // Measured: bumpy, 1.74 mm of correction, 0.50 mm off a 2.23 mm slide; flat, none at all.
    if (bumpy) CHECK(err < 0.35 * along);
    else CHECK(moved < 1e-6);
  }
}
