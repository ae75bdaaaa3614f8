// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
#include "mimic/depth/depth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <utility>
#include <vector>

#include "mimic/core/error.hpp"

namespace mimic {

namespace {

std::string dims(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// The camera-frame point seen at pixel (u, v) with depth z (metres), OpenCV pinhole.
Vec3 back_project(const Camera& cam, int u, int v, double z) {
  return Vec3((u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z);
}

// A depth depth_to_target keeps: measured (not 0 or NaN) and inside opt's range.
bool in_range(double z, const DepthOptions& opt) {
  return z > 0 && std::isfinite(z) && z >= opt.min_depth && z <= opt.max_depth;
}

// opt.smooth > 0: T's points and normals (depth_to_target's, from `image`), denoised. A depth camera's noise is fresh in every pixel
// (about 1.3 mm at 0.7 m for a Kinect-like one, against a pixel spacing of about as much), so
// the grid's normals, from the neighbouring pixels alone, point almost anywhere, and every pair
// of a fit pulls its vertex toward one noisy point along one such normal. Here each valid pixel
// gets a plane, z = a + b du + c dv, fitted by least squares to the valid pixels of the
// (2r + 1)^2 window around it whose depth lies within a slope of 3 of its own (a depth edge, the
// chin over the neck, is not smoothed across); the plane's depth at the pixel (a) and its slopes
// (b, c) give the point and its normal. A plane is unbiased on a slope and at a hole's edge,
// where a window's mean is not; on a curved patch it is off by the curvature times the window's
// spread, which is the same in every view of the face, so it cancels in a motion between two.
// Points, order and borders stay depth_to_target's, so a stride or a roi keeps its meaning.
// [u0, u1) x [v0, v1): the roi; pix: each point's pixel.
void fit_planes(Target& T, const DepthImage& image, const Camera& cam, const DepthOptions& opt, int u0, int v0,
                int u1, int v1, const std::vector<std::pair<int, int>>& pix) {
  const int r = opt.smooth;
  const int W = image.width;
  // The depths in metres, 0 where depth_to_target sees none (every pixel of the roi, not only
  // the stride's).
  std::vector<float> zb(static_cast<size_t>(W) * image.height, 0.0f);
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u)
      if (const double z = image.at(u, v) * cam.depth_scale; in_range(z, opt))
        zb[static_cast<size_t>(v) * W + u] = static_cast<float>(z);
  const int n = T.size();
  // Most windows lie whole on the skin: every pixel valid and the depths within `tol` of each
  // other. Their sums come from box sums over the pixels' bounding box (rows, then columns:
  // the count, z, du z, dv z, and the least and greatest z), and their plane in closed form;
  // the others, at holes and depth edges, are summed pixel by pixel below.
  int bu0 = u1, bu1 = u0, bv0 = v1, bv1 = v0;
  for (const auto& [u, v] : pix) bu0 = std::min(bu0, u), bu1 = std::max(bu1, u + 1), bv0 = std::min(bv0, v), bv1 = std::max(bv1, v + 1);
  bu0 = std::max(u0, bu0 - r), bu1 = std::min(u1, bu1 + r), bv0 = std::max(v0, bv0 - r), bv1 = std::min(v1, bv1 + r);
  const int bw = std::max(0, bu1 - bu0), bh = std::max(0, bv1 - bv0);
  const size_t bn = static_cast<size_t>(bw) * bh;
  std::vector<double> rc(bn), rz(bn), ruz(bn), cz(bn), cuz(bn), cvz(bn);
  std::vector<float> rlo(bn), rhi(bn), clo(bn), chi(bn);
  std::vector<int> cc(bn);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int v = bv0; v < bv1; ++v) {  // along the rows: sums over u' in [u - r, u + r]
    const float* row = zb.data() + static_cast<size_t>(v) * W;
    const size_t o = static_cast<size_t>(v - bv0) * bw;
    for (int u = bu0; u < bu1; ++u) {
      double c = 0, z = 0, uz = 0;
      float lo = kInf, hi = -kInf;
      for (int du = -r; du <= r; ++du) {
        const int uu = u + du;
        if (uu < bu0 || uu >= bu1) continue;
        const float zf = row[uu];
        if (zf == 0.0f) continue;
        c += 1, z += zf, uz += du * static_cast<double>(zf), lo = std::min(lo, zf), hi = std::max(hi, zf);
      }
      rc[o + u - bu0] = c, rz[o + u - bu0] = z, ruz[o + u - bu0] = uz, rlo[o + u - bu0] = lo, rhi[o + u - bu0] = hi;
    }
  }
  for (int v = bv0; v < bv1; ++v)  // along the columns
    for (int u = bu0; u < bu1; ++u) {
      double c = 0, z = 0, uz = 0, vz = 0;
      float lo = kInf, hi = -kInf;
      for (int dv = -r; dv <= r; ++dv) {
        const int vv = v + dv;
        if (vv < bv0 || vv >= bv1) continue;
        const size_t q = static_cast<size_t>(vv - bv0) * bw + (u - bu0);
        c += rc[q], z += rz[q], uz += ruz[q], vz += dv * rz[q], lo = std::min(lo, rlo[q]), hi = std::max(hi, rhi[q]);
      }
      const size_t q = static_cast<size_t>(v - bv0) * bw + (u - bu0);
      cc[q] = static_cast<int>(c), cz[q] = z, cuz[q] = uz, cvz[q] = vz, clo[q] = lo, chi[q] = hi;
    }
  const int full = (2 * r + 1) * (2 * r + 1);
  const double s2 = (2 * r + 1) * (r * (r + 1) * (2 * r + 1) / 3.0);  // the sum of du^2 over a whole window
  for (int j = 0; j < n; ++j) {
    const int u = pix[j].first, v = pix[j].second;
    const double zc = zb[static_cast<size_t>(v) * W + u];
    const double tol = 3.0 * r * zc / cam.fx;  // a slope of 3 over the window's half-width
    Vec3 c(0, 0, 0);
    bool fitted = false;
    const size_t q = static_cast<size_t>(v - bv0) * bw + (u - bu0);
    if (cc[q] == full && chi[q] - zc <= tol && zc - clo[q] <= tol) {
      // The plane over a whole window: its sums of du, dv and du dv vanish.
      c = Vec3(cz[q] / full - zc, cuz[q] / s2, cvz[q] / s2);
      fitted = true;
    } else {
    // Sums over the window's accepted pixels of (1, du, dv)(1, du, dv)^T and z (1, du, dv), z
    // relative to zc (float sums would lose the millimetres).
    double s0 = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0, sz = 0, suz = 0, svz = 0;
    for (int dv = std::max(-r, v0 - v); dv <= std::min(r, v1 - 1 - v); ++dv) {
      const float* row = zb.data() + static_cast<size_t>(v + dv) * W + u;
      for (int du = std::max(-r, u0 - u); du <= std::min(r, u1 - 1 - u); ++du) {
        const float zf = row[du];
        if (zf == 0.0f) continue;
        const double z = zf - zc;
        if (std::abs(z) > tol) continue;
        s0 += 1, su += du, sv += dv, suu += du * du, svv += dv * dv, suv += du * dv;
        sz += z, suz += du * z, svz += dv * z;
      }
    }
    Eigen::Matrix3d M;
    M << s0, su, sv, su, suu, suv, sv, suv, svv;
    const double det = M.determinant();
    if (s0 >= 6 && det > 1e-3 * s0 * s0 * s0) {  // not a line of pixels, nor a few
      const Vec3 x = M.inverse() * Vec3(sz, suz, svz);
      if (x.allFinite() && std::abs(x[0]) <= tol) c = x, fitted = true;
    }
    }
    const double z = zc + c[0];
    const Vec3 ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
    const Vec3 p = z * ray;
    // The surface's tangents at the pixel: d/du and d/dv of z(u, v) ray(u, v).
    const Vec3 tu = c[1] * ray + Vec3(z / cam.fx, 0, 0), tv = c[2] * ray + Vec3(0, z / cam.fy, 0);
    Vec3 nrm = tu.cross(tv);
    const Vec3 toward_camera = -p.normalized();
    if (!fitted || !(nrm.norm() > 0) || !nrm.allFinite()) nrm = T.normals.row(j).transpose();
    else nrm.normalize();
    if (nrm.dot(toward_camera) < 0) nrm = -nrm;
    T.points.row(j) = p.transpose();
    T.normals.row(j) = nrm.transpose();
  }
}

}  // namespace


Target depth_to_target(const DepthImage& depth, const Camera& cam, const DepthOptions& opt,
                       const std::string& source) {
  const int W = depth.width, H = depth.height;
  if (W != cam.width || H != cam.height)
    input_error(source, "the depth image is " + dims(W, H) + " but the camera is " + dims(cam.width, cam.height));
  if (W <= 0 || H <= 0 || depth.z.size() != static_cast<size_t>(W) * H)
    input_error(source, "the depth image holds " + std::to_string(depth.z.size()) + " values, not " + dims(W, H));
  if (!(cam.fx > 0 && cam.fy > 0 && std::isfinite(cam.fx) && std::isfinite(cam.fy) && std::isfinite(cam.cx) &&
        std::isfinite(cam.cy) && cam.depth_scale > 0 && std::isfinite(cam.depth_scale)))
    input_error(source, "invalid camera intrinsics (fx, fy, depth_scale must be positive and finite)");
  if (opt.stride < 1) input_error(source, "depth stride must be at least 1, got " + std::to_string(opt.stride));
  if (!(opt.jump > 0)) input_error(source, "depth jump must be positive");
  if (opt.smooth < 0 || opt.smooth > 50)
    input_error(source, "depth smoothing must be 0 to 50 pixels, got " + std::to_string(opt.smooth));
  if (!(opt.min_depth <= opt.max_depth))
    input_error(source, "the depth range [" + std::to_string(opt.min_depth) + ", " + std::to_string(opt.max_depth) +
                            "] is empty");

  int u0 = 0, v0 = 0, u1 = W, v1 = H;
  if (opt.roi[0] || opt.roi[1] || opt.roi[2] || opt.roi[3]) {
    u0 = opt.roi[0], v0 = opt.roi[1], u1 = opt.roi[2], v1 = opt.roi[3];
    if (!(0 <= u0 && u0 < u1 && u1 <= W && 0 <= v0 && v0 < v1 && v1 <= H))
      input_error(source, "roi " + std::to_string(u0) + " " + std::to_string(v0) + " " + std::to_string(u1) + " " +
                              std::to_string(v1) + " (u0 v0 u1 v1, half-open) is empty or not inside the " +
                              dims(W, H) + " image");
  }

  // The kept pixels form a lattice u = u0 + i stride, v = v0 + k stride. Neighbours, normals and
  // borders are taken on this lattice, so a stride behaves like processing a subsampled image.
  const int s = opt.stride;
  const int nu = (u1 - u0 + s - 1) / s, nv = (v1 - v0 + s - 1) / s;
  std::vector<int> id(static_cast<size_t>(nu) * nv, -1);  // lattice cell -> point, -1 = no data
  auto depth_at = [&](int i, int k) { return depth.at(u0 + i * s, v0 + k * s) * cam.depth_scale; };
  int n = 0;
  for (int k = 0; k < nv; ++k)
    for (int i = 0; i < nu; ++i) {
      if (in_range(depth_at(i, k), opt)) id[static_cast<size_t>(k) * nu + i] = n++;
    }
  if (n == 0) input_error(source, "no valid depth: every pixel is 0 or outside the depth range or roi");

  Target T;
  T.source = source;
  T.points.resize(n, 3);
  T.normals.resize(n, 3);
  T.on_border.assign(n, 0);
  for (int k = 0; k < nv; ++k)
    for (int i = 0; i < nu; ++i)
      if (const int j = id[static_cast<size_t>(k) * nu + i]; j >= 0)
        T.points.row(j) = back_project(cam, u0 + i * s, v0 + k * s, depth_at(i, k)).transpose();

  // Serial on purpose: about 1 ms for a 640x480 face, less than an OpenMP region costs on a
  // busy machine.
  const Points& P = T.points;
  for (int k = 0; k < nv; ++k)
    for (int i = 0; i < nu; ++i) {
      const int j = id[static_cast<size_t>(k) * nu + i];
      if (j < 0) continue;
      const Vec3 p = P.row(j).transpose();
      // The point at lattice cell (a, b) if it is a neighbour of p: present and not across a
      // depth jump. The jump is judged against the nearer depth so the relation is symmetric
      // and both sides of an edge see it.
      auto neighbour = [&](int a, int b) {
        if (a < 0 || a >= nu || b < 0 || b >= nv) return -1;
        const int m = id[static_cast<size_t>(b) * nu + a];
        if (m < 0) return -1;
        const double zm = P(m, 2);
        return std::abs(zm - p.z()) > opt.jump * std::min(zm, p.z()) ? -1 : m;
      };
      // Central difference where both neighbours exist, one-sided where only one does.
      auto tangent = [&](int before, int after) -> Vec3 {
        if (before >= 0 && after >= 0) return (P.row(after) - P.row(before)).transpose();
        if (after >= 0) return P.row(after).transpose() - p;
        if (before >= 0) return p - P.row(before).transpose();
        return Vec3::Zero();
      };
      const int left = neighbour(i - 1, k), right = neighbour(i + 1, k);
      const int up = neighbour(i, k - 1), down = neighbour(i, k + 1);
      T.on_border[j] = left < 0 || right < 0 || up < 0 || down < 0;

      const Vec3 du = tangent(left, right), dv = tangent(up, down);
      const Vec3 toward_camera = -p.normalized();
      Vec3 nrm = du.cross(dv);
      const double len = nrm.norm();
      // No normal from the grid (isolated pixel, a lone row or column, or degenerate tangents):
      // face the camera. `!(x > y)` also catches NaN.
      if (!(len > 1e-12 * du.norm() * dv.norm()) || !std::isfinite(len))
        nrm = toward_camera;
      else
        nrm /= len;
      if (nrm.dot(toward_camera) < 0) nrm = -nrm;
      T.normals.row(j) = nrm.transpose();
    }

  if (opt.smooth > 0) {
    std::vector<std::pair<int, int>> pix(n);
    for (int k = 0; k < nv; ++k)
      for (int i = 0; i < nu; ++i)
        if (const int j = id[static_cast<size_t>(k) * nu + i]; j >= 0) pix[j] = {u0 + i * s, v0 + k * s};
    fit_planes(T, depth, cam, opt, u0, v0, u1, v1, pix);
  }
  return T;
}

// ---- single pixel -------------------------------------------------------------------------

// (u, v) is inside the image when it lies on one of its pixel squares, edges included:
// -0.5 <= u <= width - 0.5 (the caller in job.cpp uses the same test). It is rounded to the
// pixel whose square holds it; the nearest valid pixel is then the one at the smallest
// Euclidean pixel distance <= search from it, the first in raster order on a tie.
Vec3 depth_pixel_point(const DepthImage& depth, const Camera& cam, double u, double v, int search) {
  const Vec3 none = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const int W = depth.width, H = depth.height;
  if (W <= 0 || H <= 0 || depth.z.size() != static_cast<size_t>(W) * H) return none;
  if (!(u >= -0.5 && u <= W - 0.5 && v >= -0.5 && v <= H - 0.5)) return none;  // also NaN
  const int uc = std::clamp(static_cast<int>(std::floor(u + 0.5)), 0, W - 1);
  const int vc = std::clamp(static_cast<int>(std::floor(v + 0.5)), 0, H - 1);
  const int r = std::max(search, 0);

  int bu = -1, bv = -1;
  long best = static_cast<long>(r) * r + 1;
  for (int y = std::max(vc - r, 0); y <= std::min(vc + r, H - 1); ++y)
    for (int x = std::max(uc - r, 0); x <= std::min(uc + r, W - 1); ++x) {
      const long d2 = static_cast<long>(x - uc) * (x - uc) + static_cast<long>(y - vc) * (y - vc);
      if (d2 < best && depth.at(x, y) != 0) best = d2, bu = x, bv = y;
    }
  if (bu < 0) return none;
  return back_project(cam, bu, bv, depth.at(bu, bv) * cam.depth_scale);
}

void onto_depth_surface(const Target& T, const Camera& cam, Points& points, double search) {
  const int W = cam.width, H = cam.height;
  if (T.size() == 0 || W <= 0 || H <= 0) return;
  // T's points by pixel: depth_to_target puts each on its own pixel's ray (denoised too).
  std::vector<int> at(static_cast<size_t>(W) * H, -1);
  for (int j = 0; j < T.size(); ++j) {
    const Vec3 p = T.points.row(j).transpose();
    if (!(p.z() > 0)) continue;
    const long u = std::lround(cam.fx * p.x() / p.z() + cam.cx), v = std::lround(cam.fy * p.y() / p.z() + cam.cy);
    if (u >= 0 && u < W && v >= 0 && v < H) at[static_cast<size_t>(v) * W + u] = j;
  }
  const int r = static_cast<int>(std::ceil(search));
  for (long l = 0; l < points.rows(); ++l) {
    const Vec3 b = points.row(l).transpose();
    if (!b.allFinite() || !(b.z() > 0)) continue;
    const Vec3 ray = b / b.z();  // z = 1
    const double ub = cam.fx * ray.x() + cam.cx, vb = cam.fy * ray.y() + cam.cy;
    if (!(ub > -r - 1 && ub < W + r && vb > -r - 1 && vb < H + r)) continue;
    // Near b: within the pixels' footprint, plus the depth noise along the ray.
    const double near2 = std::pow((search + 1) * b.z() / cam.fx + 0.02 * b.z(), 2);
    int best = -1;
    double best_d2 = search * search;
    const int uc = static_cast<int>(std::lround(ub)), vc = static_cast<int>(std::lround(vb));
    for (int v = std::max(0, vc - r); v <= std::min(H - 1, vc + r); ++v)
      for (int u = std::max(0, uc - r); u <= std::min(W - 1, uc + r); ++u) {
        const int j = at[static_cast<size_t>(v) * W + u];
        if (j < 0) continue;
        const Vec3 p = T.points.row(j).transpose();
        if ((p - b).squaredNorm() > near2) continue;
        const double du = cam.fx * (p.x() / p.z() - ray.x()), dv = cam.fy * (p.y() / p.z() - ray.y());
        if (const double d2 = du * du + dv * dv; d2 <= best_d2) best_d2 = d2, best = j;
      }
    if (best < 0) continue;
    const Vec3 p = T.points.row(best).transpose(), n = T.normals.row(best).transpose();
    const double along = n.dot(ray);
    // A plane seen nearly edge-on (at a depth edge) would send b far along its ray.
    if (!(std::abs(along) > 0.25)) continue;
    points.row(l) = (n.dot(p) / along * ray).transpose();
  }
}

}  // namespace mimic
