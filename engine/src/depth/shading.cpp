// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
// This file: a shading of a depth image, for a detector to find the face in.
#include <algorithm>
#include <array>
#include <cmath>

#include "mimic/depth/depth.hpp"
#include "mimic/geometry/render.hpp"

namespace mimic {

namespace {
// Each valid pixel's depth in metres, averaged over the valid ones of its (2 smooth + 1)^2
// window that lie within 3% of it (0 where none): a depth camera's noise would otherwise shade
// the skin as gravel, and a depth edge would be smeared into the background.
std::vector<double> smoothed_depth(const DepthImage& depth, const Camera& cam, int smooth) {
  const int W = depth.width, H = depth.height;
  std::vector<double> z(static_cast<size_t>(W) * H, 0.0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double c = depth.at(u, v);
      if (c == 0) continue;
      double sum = 0;
      int n = 0;
      for (int dv = -smooth; dv <= smooth; ++dv)
        for (int du = -smooth; du <= smooth; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const double q = depth.at(uu, vv);
          if (q == 0 || std::abs(q - c) > 0.03 * c) continue;
          sum += q, ++n;
        }
      z[static_cast<size_t>(v) * W + u] = sum / n * cam.depth_scale;
    }
  return z;
}
}  // namespace

GreyImage depth_shading(const DepthImage& depth, const Camera& cam, int smooth) {
  const int W = depth.width, H = depth.height;
  const std::vector<double> z = smoothed_depth(depth, cam, smooth);
  auto point = [&](int u, int v) {
    const double d = z[static_cast<size_t>(v) * W + u];
    return Vec3((u - cam.cx) * d / cam.fx, (v - cam.cy) * d / cam.fy, d);
  };
  GreyImage img;
  img.width = W, img.height = H;
  img.pixels.assign(static_cast<size_t>(W) * H, 0);
  for (int v = 1; v + 1 < H; ++v)
    for (int u = 1; u + 1 < W; ++u) {
      auto at = [&](int uu, int vv) { return z[static_cast<size_t>(vv) * W + uu]; };
      if (at(u, v) == 0 || at(u - 1, v) == 0 || at(u + 1, v) == 0 || at(u, v - 1) == 0 || at(u, v + 1) == 0) continue;
      const Vec3 p = point(u, v);
      const Vec3 n = (point(u + 1, v) - point(u - 1, v)).cross(point(u, v + 1) - point(u, v - 1));
      // Seen along the pixel's ray, the image's down made orthogonal to it.
      const Vec3 fwd = p.normalized(), down = (Vec3::UnitY() - fwd.y() * fwd).normalized();
      const double s = shade(n.normalized(), fwd, down);
      if (std::isfinite(s)) img.pixels[static_cast<size_t>(v) * W + u] = static_cast<uint8_t>(std::min(255.0, 255.0 * s));
    }
  return img;
}

}  // namespace mimic

namespace mimic {

Mesh depth_mesh(const DepthImage& depth, const Camera& cam, const PixelBox& box, int smooth) {
  const int W = depth.width, H = depth.height;
  const std::vector<double> z = smoothed_depth(depth, cam, smooth);
  const int u0 = std::clamp(box.u0, 0, W), u1 = std::clamp(box.u1, 0, W);
  const int v0 = std::clamp(box.v0, 0, H), v1 = std::clamp(box.v1, 0, H);
  auto at = [&](int u, int v) { return z[static_cast<size_t>(v) * W + u]; };
  // Two triangles a 2 x 2 block, each where its three pixels are valid and within 3% of each
  // other's depth (not across a depth edge); a vertex for each pixel a triangle uses.
  std::vector<std::array<int, 3>> tris;
  auto tri = [&](int a, int b, int c) {
    const double za = z[a], zb = z[b], zc = z[c];
    if (za > 0 && zb > 0 && zc > 0 && std::max({za, zb, zc}) <= 1.03 * std::min({za, zb, zc})) tris.push_back({a, c, b});
  };
  for (int v = v0; v + 1 < v1; ++v)
    for (int u = u0; u + 1 < u1; ++u) {
      const int i = v * W + u;
      tri(i, i + 1, i + W);
      tri(i + 1, i + W + 1, i + W);
    }
  TriMesh m;
  std::vector<TriMesh::VertexHandle> vh(static_cast<size_t>(W) * H);
  for (const auto& t : tris)
    for (int i : t)
      if (!vh[i].is_valid()) {
        const int u = i % W, v = i / W;
        const double d = at(u, v);
        vh[i] = m.add_vertex(TriMesh::Point((u - cam.cx) * d / cam.fx, (v - cam.cy) * d / cam.fy, d));
      }
  for (const auto& t : tris) m.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
  return Mesh(std::move(m));
}

}  // namespace mimic
