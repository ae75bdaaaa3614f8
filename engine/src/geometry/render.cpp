// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This file: a mesh rendered to an image, orthographic, with a z-buffer.
#include "mimic/geometry/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mimic {

namespace {
constexpr double kLightAbove = 30.0 * M_PI / 180.0;  // radians
}  // namespace

Eigen::Vector3d OrthoView::project(const Vec3& x) const {
  const Vec3 d = x - centre;
  return {d.dot(right) * scale + 0.5 * (width - 1), d.dot(down) * scale + 0.5 * (height - 1), d.dot(forward())};
}

bool MeshRender::covered(int u, int v) const {
  return u >= 0 && v >= 0 && u < view.width && v < view.height && triangle[static_cast<size_t>(v) * view.width + u] >= 0;
}

Vec3 MeshRender::surface_point(int u, int v) const {
  if (!covered(u, v)) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const double z = depth[static_cast<size_t>(v) * view.width + u];
  return view.centre + (u - 0.5 * (view.width - 1)) / view.scale * view.right +
         (v - 0.5 * (view.height - 1)) / view.scale * view.down + z * view.forward();
}

double shade(const Vec3& normal, const Vec3& forward, const Vec3& down) {
  // Measured on the shared cases, against lighting from the camera: dlib68's points on B's
  // depth views, median 4.5 -> 3.7 mm from the cases' own; A's on its mesh 2.21 -> 2.02 mm;
  // s01's video with no base-point file 0.79 -> 0.57 of the lower baseline (docs/cli.md).
  const Vec3 light = std::cos(kLightAbove) * forward + std::sin(kLightAbove) * down;  // the way it travels
  const Vec3 n = normal.dot(forward) > 0 ? Vec3(-normal) : normal;                    // toward the viewer
  return 0.1 + 0.9 * std::max(0.0, -n.dot(light));
}

MeshRender render_mesh(const Mesh& mesh, const OrthoView& view) {
  MeshRender r;
  r.view = view;
  const int W = view.width, H = view.height;
  const size_t N = static_cast<size_t>(W) * H;
  r.image.width = W, r.image.height = H;
  r.image.pixels.assign(N, 0);
  r.triangle.assign(N, -1);
  r.depth.assign(N, std::numeric_limits<double>::infinity());
  const Points P = mesh.positions();
  const Triangles F = mesh.faces();
  const Vec3 fwd = view.forward();
  std::vector<Eigen::Vector3d> q(P.rows());
  std::vector<double> lit(P.rows());
  for (int i = 0; i < P.rows(); ++i) {
    q[i] = view.project(P.row(i).transpose());
    lit[i] = shade(mesh.normal(i), fwd, view.down);
  }
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d &a = q[F(f, 0)], &b = q[F(f, 1)], &c = q[F(f, 2)];
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (!(std::abs(area) > 1e-12)) continue;  // edge-on, or not finite
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int u1 = std::min(W - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int v1 = std::min(H - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        // Barycentrics of the pixel centre; both windings are drawn.
        const double wa = ((b.x() - u) * (c.y() - v) - (b.y() - v) * (c.x() - u)) / area;
        const double wb = ((c.x() - u) * (a.y() - v) - (c.y() - v) * (a.x() - u)) / area;
        const double wc = 1.0 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * a.z() + wb * b.z() + wc * c.z();
        const size_t i = static_cast<size_t>(v) * W + u;
        if (z >= r.depth[i]) continue;
        r.depth[i] = z;
        r.triangle[i] = f;
        const double s = wa * lit[F(f, 0)] + wb * lit[F(f, 1)] + wc * lit[F(f, 2)];
        r.image.pixels[i] = static_cast<uint8_t>(std::clamp(255.0 * s, 1.0, 255.0));  // the skin is never background
      }
  }
  return r;
}

OrthoView view_of(const Points& points, const Vec3& front, const Vec3& up, int width, int height, double fill) {
  OrthoView view;
  const Vec3 fwd = -front.normalized();
  view.down = -(up - up.dot(fwd) * fwd).normalized();
  view.right = view.down.cross(fwd);
  view.width = width, view.height = height;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i = 0; i < points.rows(); ++i) {
    const Vec3 p = points.row(i).transpose();
    const Eigen::Vector2d s(p.dot(view.right), p.dot(view.down));
    lo = lo.cwiseMin(s), hi = hi.cwiseMax(s);
  }
  const Eigen::Vector2d mid = 0.5 * (lo + hi), size = (hi - lo).cwiseMax(1e-12);
  view.centre = mid.x() * view.right + mid.y() * view.down;
  view.scale = fill * std::min(width / size.x(), height / size.y());
  return view;
}

}  // namespace mimic
