#pragma once
// eval: the measures of `mimic eval` and `mimic bench`, defined once.
// Base points as a landmark detector gives them: a pixel in the target's depth image, off by a
// few pixels, then looked up in the image (read_view does, for pixel base points). The shared
// cases' base points are within about 1 mm of the truth; a real detector is several mm off.
#include <cstdint>
#include <random>
#include <string>

#include "mimic/depth/depth.hpp"

namespace mimic {

// Standard normal draws that are the same with every standard library: std::mt19937's words are
// fixed by the standard, std::normal_distribution's algorithm is each library's own. Box-Muller
// on 53-bit uniforms built from the raw words (as genrand_res53 does).
class PortableNormal {
 public:
  explicit PortableNormal(std::mt19937 rng) : rng_(rng) {}
  double operator()();

 private:
  double uniform();  // in [0, 1), 53 bits
  std::mt19937 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// The generator of one stream of a run: std::seed_seq{seed, FNV-1a of `stream`}, both fixed by
// the standard, so a stream's draws depend on its name and the seed only, not on which other
// streams a run draws from or in what order.
std::mt19937 stream_rng(std::uint32_t seed, const std::string& stream);

// The base points of `base_target` (any format read_target_base reads) as pixels (#L by 2,
// u v; NaN rows where a point is missing), each moved by N(0, sigma_px^2) in u and in v and kept
// on the image. 3D rows (camera frame, metres) are projected with `cam` first (OpenCV pinhole);
// pixel rows are taken as they are. sigma_px must be > 0 (InputError naming `option` otherwise);
// the draws come from stream_rng(seed, stream).
Eigen::MatrixX2d noisy_base_pixels(const std::string& base_target, const Camera& cam, double sigma_px,
                                   std::uint32_t seed, const std::string& stream, const std::string& option);

// Pixels as a base-point file for --base-target: "u v" a line, "nan nan" for a missing point,
// in full precision.
std::string base_pixels_text(const Eigen::MatrixX2d& pixels);

}  // namespace mimic
