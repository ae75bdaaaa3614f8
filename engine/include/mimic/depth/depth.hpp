#pragma once
// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
// This header: depth images as targets, OpenCV convention (x right, y down, z forward; pixel
// centres at integers; u = fx x / z + cx).
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mimic/core/image.hpp"
#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"
#include "mimic/io/depth_image.hpp"

namespace mimic {

struct DepthOptions {
  int stride = 1;            // keep every stride-th pixel in u and v
  double min_depth = 0.0;    // metres; pixels nearer are dropped
  double max_depth = std::numeric_limits<double>::infinity();  // metres; farther are dropped
  std::array<int, 4> roi{0, 0, 0, 0};  // u0 v0 u1 v1, half-open; all zero = the whole image
  // Neighbours whose depths differ by more than jump * z are not neighbours (a depth edge):
  // normals are not smeared across it and both sides count as a border.
  double jump = 0.05;
  // Denoising, in pixels: each valid pixel's depth and normal from the plane fitted by least
  // squares to the valid pixels of the (2 smooth + 1)^2 window around it that lie within a slope
  // of 3 of its own depth (a depth camera's noise is fresh in every pixel, and a plane over a few
  // millimetres of skin averages it out without smoothing across a depth edge). 0: as read.
  int smooth = 0;
};

// Back-projects every valid pixel (raster order), with normals from the pixel grid oriented
// toward the camera (or from the plane of opt.smooth), and marks border pixels (next to a hole,
// a depth jump or the image edge).
Target depth_to_target(const DepthImage& depth, const Camera& cam, const DepthOptions& opt,
                       const std::string& source);

// The 3D point seen at pixel (u, v): the nearest valid pixel within `search` pixels, NaN if none.
Vec3 depth_pixel_point(const DepthImage& depth, const Camera& cam, double u, double v, int search = 3);

// Each row b of `points` (#n by 3, camera frame, metres) moved along its own ray onto T
// (depth_to_target's of `cam`'s image, still in the camera frame): to where the ray meets the
// tangent plane of the point of T whose ray is nearest, if that is within `search` pixels and
// near b; b as it is otherwise (NaN rows too). A base point's depth is one pixel's, with its
// noise (and quantised to the PNG's unit); on T denoised (DepthOptions::smooth) it gets the
// plane's depth, averaged over the window. T's points are found by their pixels, not a
// kd-tree: T gets its tree once it is in F's frame.
void onto_depth_surface(const Target& T, const Camera& cam, Points& points, double search = 2);

// The depth as a face would look lit from above the camera (shade(), render.hpp; its normals
// from the depth averaged over (2 smooth + 1)^2 pixels), black where there is no depth: what a
// detector can find a face in when there is no intensity image. Same size as `depth`.
GreyImage depth_shading(const DepthImage& depth, const Camera& cam, int smooth = 2);
// The depth image's pixels within `box` (pixels, clamped to the image) as a triangle mesh in the
// camera frame (metres), denoised as depth_shading does: a vertex a valid pixel, two triangles a
// 2 x 2 block where they do not cross a depth edge. Pixels without depth are not vertices.
Mesh depth_mesh(const DepthImage& depth, const Camera& cam, const PixelBox& box, int smooth = 2);

}  // namespace mimic
