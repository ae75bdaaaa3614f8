// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This file: a job's base points found by a detector, and what it writes of them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>
#include <nlohmann/json.hpp>
#include <string>

#include "fit/detect_detail.hpp"
#include "mimic/core/error.hpp"
#include "mimic/depth/depth.hpp"
#include "mimic/fit/align.hpp"
#include "mimic/fit/landmarks.hpp"
#include "mimic/io/base_point_file.hpp"

namespace mimic::fit_detail {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Each pixel's point in the depth (camera frame), NaN where it has none.
Points depth_points(const Eigen::MatrixX2d& px, const DepthImage& depth, const Camera& cam) {
  Points at(px.rows(), 3);
  for (int l = 0; l < px.rows(); ++l) at.row(l) = depth_pixel_point(depth, cam, px(l, 0), px(l, 1)).transpose();
  return at;
}

// Of the detection's fits (its points and its alternatives), the one whose points, looked up in
// the depth, F's base points fit best by a similarity: B's face is not A's, but it is a face, and
// a fit with a contour on the neck or the cheek is not one. The RMS over the points both have,
// after the best similarity, in F's units.
Eigen::MatrixX2d most_face_like(const Detection& d, const DepthImage& depth, const Camera& cam, const BasePoints& base) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::MatrixX2d chosen = d.pixels;
  std::vector<const Eigen::MatrixX2d*> fits{&d.pixels};
  for (const auto& a : d.alternatives) fits.push_back(&a);
  for (const Eigen::MatrixX2d* px : fits) {
    const Points at = depth_points(*px, depth, cam);
    std::vector<int> rows;
    for (int l = 0; l < px->rows() && l < base.size(); ++l)
      if (at.row(l).allFinite() && base.ref_anchor.row(l).allFinite()) rows.push_back(l);
    if (rows.size() < 8) continue;
    const Points src = at(rows, Eigen::all), dst = base.ref_anchor(rows, Eigen::all);
    const double rms = residual_rms(umeyama(src, dst, true), src, dst);
    if (rms < best) best = rms, chosen = *px;
  }
  return chosen;
}
// The view a detector sees B's face best from, in the camera's frame: turned about the camera's
// vertical and its axis until B's eyes lie level across it, as A's do across A's face. B's
// left-right axis is A's (from its eye corners), turned by the rigid motion that takes B's
// stable points (eye corners and nose, `px` looked up in the depth) onto A's, robustly (RANSAC:
// a few wrong points do not turn it). The camera's pitch is kept: a face's own front is not
// defined up and down (the plane of the eyes and the mouth leans some 15 degrees back from
// the way the face looks), and a camera sees a face about level. Unchanged where fewer than 6
// points have depth; at most 40 degrees off the camera's axis, beyond which the camera did not
// see what the view would show.
void face_front(const Eigen::MatrixX2d& px, const DepthImage& depth, const Camera& cam, const BasePoints& base, Vec3& front,
                Vec3& up) {
  const Points& A = base.ref_anchor;
  if (px.rows() < kBasePointCount || A.rows() < kBasePointCount) return;
  const Points at = depth_points(px, depth, cam);
  std::vector<int> rows;
  for (int l : kStableRows)
    if (at.row(l).allFinite() && A.row(l).allFinite()) rows.push_back(l);
  if (rows.size() < 6) return;
  const Points src = at(rows, Eigen::all), dst = A(rows, Eigen::all);
  const Eigen::Matrix3d R = align_base_points(src, dst, "rigid").transform.rotation;  // camera -> A
  const Vec3 right_A = 0.5 * (A.row(6) + A.row(9) - A.row(0) - A.row(3)).transpose();  // R eye to L eye
  if (!right_A.allFinite() || !(right_A.norm() > 0)) return;
  const Vec3 r = (R.transpose() * right_A).normalized(), axis(0, 0, -1);
  Vec3 f = axis - axis.dot(r) * r;
  if (!(f.norm() > 1e-6)) return;
  f.normalize();
  const double limit = 40.0 * M_PI / 180.0, angle = std::acos(std::clamp(f.dot(axis), -1.0, 1.0));
  if (angle > limit) f = Eigen::AngleAxisd(angle - limit, f.cross(axis).normalized()) * f;
  front = f, up = f.cross(r).normalized();
}

// A still's points found again on renders of the depth's surface around the face `d` found,
// looking along the camera's axis turned level (face_front), as `mimic landmarks` finds A's:
// the face scaled to 60% of a 480-pixel render and looked at a few times, shifted and scaled a
// little, the surface points averaged. With merge_unmoved_detections, it took the shared
// stills' two fits from 0.96 / 1.03 / 0.71 / 0.85 of the lower baseline (the four identity
// pairs) to 0.84 / 0.67 / 0.70 / 0.75 (docs/cli.md, "Detected base points"). Turning the view until the detector scores best, as on
// a mesh, tilted the head and put the eyes 6 to 13 px low; a front from the plane of the eye and
// mouth corners inherits their error. Rows the renders found no surface for keep the camera
// view's point.
void frontal_points(const DepthImage& depth, const Camera& cam, const BasePoints& base, Detector& detector, Detection& d) {
  const int w = (d.face.u1 - d.face.u0) / 2, h = (d.face.v1 - d.face.v0) / 2;
  const Mesh surface = depth_mesh(depth, cam, {d.face.u0 - w, d.face.v0 - h, d.face.u1 + w, d.face.v1 + h});
  if (surface.n_faces() == 0) return;
  Vec3 front(0, 0, -1), up(0, -1, 0);
  face_front(d.pixels, depth, cam, base, front, up);
  const MeshLandmarks m = find_mesh_landmarks(surface, detector, 480, 320, front, up);
  if (!m.found) return;
  for (int l = 0; l < m.surface.rows() && l < d.pixels.rows(); ++l) {
    const Vec3 x = m.surface.row(l).transpose();
    if (x.allFinite() && x.z() > 0) d.pixels.row(l) << cam.fx * x.x() / x.z() + cam.cx, cam.fy * x.y() / x.z() + cam.cy;
  }
}
// How far the points, looked up in the depth, have a nose: how much nearer the camera its tip
// is than the outer eye corners, over their distance apart. A face's is a fifth to a third (a
// pucker turned 20 degrees, with the points a few pixels off, 0.09); a wall's none. Infinite
// where one of the three has no depth: nothing to tell.
double nose_height(const Eigen::MatrixX2d& px, const DepthImage& depth, const Camera& cam) {
  const double unknown = std::numeric_limits<double>::infinity();
  if (px.rows() < kBasePointCount) return unknown;
  auto at = [&](int l) { return depth_pixel_point(depth, cam, px(l, 0), px(l, 1)); };
  const Vec3 right = at(0), left = at(9), tip = at(14);  // R_eye_outer_corner, L_eye_outer_corner, nose_tip
  if (!right.allFinite() || !left.allFinite() || !tip.allFinite()) return unknown;
  return (0.5 * (right.z() + left.z()) - tip.z()) / (right - left).norm();
}
}  // namespace

void detect_base_points(const JobOptions& opt, const DepthImage& depth, const Camera& cam, const BasePoints& base,
                        Detector* detector, Eigen::MatrixX2d& pixels, BaseDetection* detection) {
  if (!detector) throw std::logic_error("read_view: base points to detect and no detector");
  if (base.size() != kBasePointCount)
    input_error(opt.base_reference, "has " + std::to_string(base.size()) + " base points; detected base points are the " +
                                        std::to_string(kBasePointCount) + " of the iBUG markup in mimic's order "
                                        "(give --base-target, or a --base-ref of those 32)");
  const auto t0 = Clock::now();
  GreyImage grey;
  std::string on;
  if (!opt.image.empty()) {
    grey = read_grey_png(opt.image);
    if (grey.width != depth.width || grey.height != depth.height)
      input_error(opt.image, "the image is " + std::to_string(grey.width) + "x" + std::to_string(grey.height) +
                                 " but the depth image " + opt.target + " is " + std::to_string(depth.width) + "x" +
                                 std::to_string(depth.height) + ": an image registered to the depth has its size");
    on = opt.image;
  } else {
    grey = depth_shading(depth, cam);
    on = "shading of " + opt.target;
  }
  const PixelBox hint = detection ? detection->face : PixelBox{};
  Detection d = detector->detect(grey, hint, true);
  // A video's detector follows the last face without searching, and fits a face's shape to
  // whatever is there (a wall had a face): where that has no nose, the face is searched for
  // again. A video's frame whose points then have less of one than a tenth goes on without them,
  // its pose the last frame's (with no base-point file, s01 went from 1.23 to 0.79 of the lower
  // baseline, s06 and s07 stayed at 0.57 and 0.55); a still keeps what the search found.
  if (d.found && detection && detection->missing_ok) {
    double nose = nose_height(d.pixels, depth, cam);
    if (nose < 0.05 && !hint.empty()) d = detector->detect(grey, PixelBox{}, true), nose = nose_height(d.pixels, depth, cam);
    if (d.found && nose < 0.1) d.found = false, d.pixels.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  if (d.found && !d.alternatives.empty()) d.pixels = most_face_like(d, depth, cam, base);
  if (d.found && opt.image.empty() && !(detection && detection->missing_ok)) {
    on = "views of " + opt.target;
    frontal_points(depth, cam, base, *detector, d);
  }
  if (!d.found && detection && detection->missing_ok) {
    pixels = d.pixels;
    detection->on = on, detection->detector = opt.detector.str(), detection->pixels = d.pixels;
    detection->found = false;
    detection->ms = ms_since(t0);
    return;
  }
  if (!d.found)
    input_error(opt.image.empty() ? opt.target : opt.image,
                "no face found in " + (opt.image.empty() ? std::string("the shading of the depth") : std::string("the image")) +
                    " (give --base-target, or an --image registered to the depth)");
  pixels = d.pixels;
  if (detection) {
    detection->on = on, detection->detector = opt.detector.str(), detection->pixels = d.pixels;
    detection->face = d.face, detection->score = d.score, detection->found = true;
    detection->ms = ms_since(t0);
  }
}

}  // namespace mimic::fit_detail

namespace mimic {

void merge_unmoved_detections(Inputs& expr, Inputs& neutral) {
  if (!expr.detection || !neutral.detection || expr.base.size() != neutral.base.size()) return;
  const double h = neutral.T.spacing();
  if (!(h > 0)) return;
  // Distance from x to `on`'s surface along the nearest point's normal; infinite off it.
  auto off = [h](const Target& on, const Vec3& x) {
    const int q = on.index().nearest(x, 4 * h);
    return q < 0 ? std::numeric_limits<double>::infinity() : std::abs(on.normals.row(q).dot(x.transpose() - on.points.row(q)));
  };
  std::vector<int>& merged = expr.detection->merged;
  merged.clear();
  for (int l = 0; l < expr.base.size(); ++l) {
    if (!expr.base.target.row(l).allFinite() || !neutral.base.target.row(l).allFinite()) continue;
    const Vec3 p1 = expr.base.target.row(l).transpose(), p0 = neutral.base.target.row(l).transpose();
    if ((p1 - p0).norm() > 10 * h || off(neutral.T, p1) > h || off(expr.T, p0) > h) continue;
    const Vec3 mean = 0.5 * (p0 + p1);
    expr.base.target.row(l) = neutral.base.target.row(l) = mean.transpose();
    merged.push_back(l);
  }
  neutral.detection->merged = merged;
}

}  // namespace mimic

namespace mimic::fit_detail {

std::string detect_reference_base(const JobOptions& opt, const Mesh& F, Detector* detector, BasePoints& base) {
  if (!detector) throw std::logic_error("load_inputs: F's base points to detect and no detector");
  const MeshLandmarks m = find_mesh_landmarks(F, *detector);
  if (!m.found)
    input_error(opt.reference, "no face found in any of " + std::to_string(m.views_tried) +
                                   " views of the mesh to put its base points on (give --base-ref)");
  const auto& names = base_point_names();
  base.names.assign(names.begin(), names.end());
  base.ref_vertex = m.vertex;
  base.ref_anchor = m.points;
  char score[32];
  std::snprintf(score, sizeof score, "%.3f", m.score);
  return reference_base_text(base.names, m.vertex, m.points,
                             "i name vertex(0-based) x y z   (" + opt.reference + ", the mesh's frame and units)\nfound by " +
                                 std::string(kMeshLandmarksDetector) + " on views of the mesh (as mimic landmarks), score " + score +
                                 ": correct a line and give the file back with --base-ref");
}

std::string detected_base_file(const Inputs& in) {
  const BaseDetection& d = *in.detection;
  std::string s = "# base points detected by " + d.detector + " in " + d.on + "\n# u v (pixels), one line a base point: ";
  s += "correct a line and give the file back with --base-target\n";
  char line[96];
  for (int l = 0; l < d.pixels.rows(); ++l) {
    if (d.pixels.row(l).allFinite())
      std::snprintf(line, sizeof line, "%.2f %.2f", d.pixels(l, 0), d.pixels(l, 1));
    else
      std::snprintf(line, sizeof line, "nan nan");
    s += std::string(line) + "  # " + (l < static_cast<int>(in.base.names.size()) ? in.base.names[l] : "") + "\n";
  }
  return s;
}

nlohmann::json detection_json(const Inputs& in) {
  const BaseDetection& d = *in.detection;
  nlohmann::json pts = nlohmann::json::array();
  for (int l = 0; l < d.pixels.rows(); ++l) {
    nlohmann::json p = {{"name", l < static_cast<int>(in.base.names.size()) ? in.base.names[l] : ""}};
    if (d.pixels.row(l).allFinite()) p["pixel"] = {d.pixels(l, 0), d.pixels(l, 1)};
    if (l < in.base.target.rows() && in.base.target.row(l).allFinite())
      p["point"] = {in.base.target(l, 0), in.base.target(l, 1), in.base.target(l, 2)};
    pts.push_back(p);
  }
  nlohmann::json merged = nlohmann::json::array();
  for (int l : d.merged) merged.push_back(l < static_cast<int>(in.base.names.size()) ? in.base.names[l] : std::to_string(l));
  return {{"on", d.on}, {"detector", d.detector}, {"score", d.score}, {"merged_with_other_view", merged},
          {"face", {d.face.u0, d.face.v0, d.face.u1, d.face.v1}}, {"ms", d.ms}, {"points", pts}};
}

}  // namespace mimic::fit_detail
