// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This file: A's base points found on the mesh.
#include "mimic/fit/landmarks.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <limits>

#include "mimic/geometry/point_index.hpp"

namespace mimic {

namespace {

struct Candidate {
  Vec3 front, up;
  Detection det;
  OrthoView view;
};

Eigen::Matrix3d rotation(const Vec3& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

// The detector on `mesh` seen along -front with `up` up; `view` is filled.
Detection look(const Mesh& mesh, const Points& P, Detector& detector, const Vec3& front, const Vec3& up, int w, int h,
               double fill, OrthoView& view, MeshRender* keep = nullptr) {
  view = view_of(P, front, up, w, h, fill);
  MeshRender r = render_mesh(mesh, view);
  Detection d = detector.detect(r.image);
  if (keep) *keep = std::move(r);
  return d;
}

// A view like `base` but scaled and centred so that the detected face box `box` (pixels of
// `base`) fills `fill` of an image w x h high, shifted by (du, dv) of the box's size.
OrthoView zoom(const OrthoView& base, const PixelBox& box, int w, int h, double fill, double du = 0, double dv = 0) {
  OrthoView v = base;
  const double bu = 0.5 * (box.u0 + box.u1), bv = 0.5 * (box.v0 + box.v1), bh = box.v1 - box.v0;
  v.centre = base.centre + ((bu + du * bh) - 0.5 * (base.width - 1)) / base.scale * base.right +
             ((bv + dv * bh) - 0.5 * (base.height - 1)) / base.scale * base.down;
  v.scale = base.scale * fill * h / bh;
  v.width = w, v.height = h;
  return v;
}

}  // namespace

MeshLandmarks find_mesh_landmarks(const Mesh& mesh, Detector& detector, int size, int search, const Vec3& front0,
                                  const Vec3& up0) {
  MeshLandmarks out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.pixels.setConstant(kBasePointCount, 2, nan);
  out.vertex.assign(kBasePointCount, -1);
  out.surface.setConstant(kBasePointCount, 3, nan);
  out.points.setConstant(kBasePointCount, 3, nan);
  const Points P = mesh.positions();
  if (P.rows() < 3 || mesh.n_faces() == 0) return out;

  // Candidate fronts: the world axes and the principal axes, both ways; ups: the other two
  // axes of the same frame, both ways (a detector wants the face upright).
  const Vec3 mean = P.colwise().mean().transpose();
  const Points C = P.rowwise() - mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(C.transpose() * C);
  std::vector<Eigen::Matrix3d> frames{Eigen::Matrix3d::Identity()};
  if (pca.info() == Eigen::Success) frames.push_back(pca.eigenvectors());
  std::vector<Candidate> tried;
  Candidate best;
  best.det.score = -std::numeric_limits<double>::infinity();
  if (front0.norm() > 0 && up0.norm() > 0) {
    Candidate c{front0.normalized(), up0.normalized(), {}, {}};
    c.det = look(mesh, P, detector, c.front, c.up, search, search, 0.8, c.view);
    ++out.views_tried;
    if (c.det.found) best = c;
  }
  const bool given_view = best.det.found;  // kept as it is: not searched, not turned
  if (!given_view)
    for (const auto& axes : frames)
    for (int i = 0; i < 3; ++i)
      for (int s : {1, -1}) {
        const Vec3 front = s * axes.col(i);
        for (int j = 0; j < 3; ++j) {
          if (j == i) continue;
          for (int t : {1, -1}) {
            const Vec3 up = t * axes.col(j);
            bool seen = false;  // the principal axes may be the world axes
            for (const auto& c : tried) seen |= c.front.dot(front) > 0.995 && c.up.dot(up) > 0.995;
            if (seen) continue;
            Candidate c{front, up, {}, {}};
            c.det = look(mesh, P, detector, front, up, search, search, 0.8, c.view);
            ++out.views_tried;
            if (c.det.found && c.det.score > best.det.score) best = c;
            tried.push_back(std::move(c));
          }
        }
      }
  if (!best.det.found) return out;

  // Refine the front: small turns about the image's vertical and horizontal axes, while one
  // scores better (the detector scores a frontal face higher).
  const std::vector<double> steps = given_view ? std::vector<double>{} : std::vector<double>{16.0, 8.0, 4.0};
  for (double step : steps) {
    bool better = true;
    for (int round = 0; better && round < 4; ++round) {
      better = false;
      const Vec3 vert = -best.view.down, horiz = best.view.right;
      for (const auto& [axis, deg] : {std::pair{vert, step}, {vert, -step}, {horiz, step}, {horiz, -step}}) {
        const Eigen::Matrix3d R = rotation(axis, deg);
        Candidate c{R * best.front, R * best.up, {}, {}};
        c.det = look(mesh, P, detector, c.front, c.up, search, search, 0.8, c.view);
        ++out.views_tried;
        if (c.det.found && c.det.score > best.det.score) best = c, better = true;
      }
    }
  }

  // The final renders: the face about 60% of the height, a few shifts and scales; the points'
  // surface positions are averaged over the renders that found the face.
  const int W = size * 4 / 3, H = size;
  const PixelBox box = best.det.face;
  const std::vector<std::array<double, 3>> jitter{{0, 0, 0.6}, {0.04, 0, 0.6}, {-0.04, 0, 0.6}, {0, 0.04, 0.6},
                                                  {0, -0.04, 0.6}, {0, 0, 0.5}, {0, 0, 0.7}};
  Points sum = Points::Zero(kBasePointCount, 3);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(kBasePointCount);
  double best_score = -std::numeric_limits<double>::infinity();
  for (const auto& [du, dv, fill] : jitter) {
    MeshRender r = render_mesh(mesh, zoom(best.view, box, W, H, fill, du, dv));
    const Detection d = detector.detect(r.image);
    ++out.views_tried;
    if (!d.found) continue;
    for (int l = 0; l < kBasePointCount; ++l) {
      // The pixel's surface point; off the mesh (a point on the silhouette), the nearest
      // covered pixel within 8 (an ICT eye is a hole in the mesh).
      const int u = static_cast<int>(std::lround(d.pixels(l, 0))), v = static_cast<int>(std::lround(d.pixels(l, 1)));
      Vec3 x = Vec3::Constant(nan);
      double best_d2 = 1e9;
      for (int dv2 = -8; dv2 <= 8; ++dv2)
        for (int du2 = -8; du2 <= 8; ++du2)
          if (r.covered(u + du2, v + dv2) && du2 * du2 + dv2 * dv2 < best_d2)
            best_d2 = du2 * du2 + dv2 * dv2, x = r.surface_point(u + du2, v + dv2);
      if (!x.allFinite()) continue;
      sum.row(l) += x.transpose();
      ++count[l];
    }
    if (fill == 0.6 && du == 0 && dv == 0) {
      out.render = std::move(r);
      out.pixels = d.pixels;
      out.score = d.score;
      best_score = d.score;
    }
  }
  if (count.maxCoeff() == 0) return out;
  if (!std::isfinite(best_score)) {  // the main render found nothing: show the search's view
    out.render = render_mesh(mesh, zoom(best.view, box, W, H, 0.6));
    out.score = best.det.score;
  }
  const PointIndex index(P);
  for (int l = 0; l < kBasePointCount; ++l) {
    if (count[l] == 0) continue;
    const Vec3 x = sum.row(l).transpose() / count[l];
    out.surface.row(l) = x.transpose();
    out.vertex[l] = index.nearest(x, std::numeric_limits<double>::infinity());
    if (out.vertex[l] >= 0) out.points.row(l) = P.row(out.vertex[l]);
    // The point as the picture shows it: where the vertex projects in the main render.
    const Eigen::Vector3d q = out.render.view.project(out.points.row(l).transpose());
    out.pixels.row(l) << q.x(), q.y();
  }
  out.found = true;
  return out;
}

}  // namespace mimic
