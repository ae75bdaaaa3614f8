#pragma once
// io: reading and writing files, one file per format. Every reader throws InputError("<file>: <problem>").
// This header: a depth camera's files, camera.json (pinhole intrinsics, OpenCV convention) and
// the 16-bit PNG of z (0 = no data).
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/image.hpp"

namespace mimic {

struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  double depth_scale = 0.001;  // metres per PNG unit
};
// Reads camera.json (keys fx, fy, cx, cy, width, height, depth_scale). InputError names the key.
Camera read_camera(const std::string& path);

struct DepthImage {
  int width = 0, height = 0;
  std::vector<uint16_t> z;  // row-major, PNG units, 0 = no data
  uint16_t at(int u, int v) const { return z[static_cast<size_t>(v) * width + u]; }
};
// Reads a 16-bit single-channel PNG; InputError on another bit depth or channel count.
DepthImage read_depth_png(const std::string& path);

// An intensity image registered to a depth image (infrared or colour), as 8-bit grey: 8- or
// 16-bit grey, RGB or RGBA, palette; colour by luma; 16-bit grey stretched so that its
// brightest 0.5% saturate. InputError naming the file otherwise.
GreyImage read_grey_png(const std::string& path);

}  // namespace mimic
