// eval: the measures of `mimic eval` and `mimic bench`, defined once.
#include "mimic/eval/base_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mimic/geometry/base_points.hpp"
#include "mimic/core/error.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"

namespace mimic {

double PortableNormal::uniform() {
  const std::uint32_t a = rng_() >> 5, b = rng_() >> 6;  // 27 and 26 bits
  return (a * 67108864.0 + b) / 9007199254740992.0;      // (a 2^26 + b) / 2^53
}

double PortableNormal::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(1.0 - uniform()));  // 1 - u is in (0, 1]: no log(0)
  const double t = 2.0 * M_PI * uniform();
  spare_ = r * std::sin(t), has_spare_ = true;
  return r * std::cos(t);
}

std::mt19937 stream_rng(std::uint32_t seed, const std::string& stream) {
  std::uint32_t h = 2166136261u;  // FNV-1a, 32 bits
  for (unsigned char c : stream) h = (h ^ c) * 16777619u;
  std::seed_seq seq{seed, h};
  return std::mt19937(seq);
}

Eigen::MatrixX2d noisy_base_pixels(const std::string& base_target, const Camera& cam, double sigma_px,
                                   std::uint32_t seed, const std::string& stream, const std::string& option) {
  if (!(sigma_px > 0) || !std::isfinite(sigma_px))
    throw InputError(option + " must be a positive number of pixels (got " + std::to_string(sigma_px) + ")");
  BasePoints base;
  Eigen::MatrixX2d px;
  read_target_base(base_target, base, &px);
  PortableNormal normal(stream_rng(seed, stream));
  for (long l = 0; l < px.rows(); ++l) {
    const Vec3 x = base.target.row(l).transpose();
    if (!px.row(l).allFinite() && x.allFinite() && x.z() > 0)
      px.row(l) << cam.fx * x.x() / x.z() + cam.cx, cam.fy * x.y() / x.z() + cam.cy;
    // Every row draws its two numbers, missing or not, so one point's noise does not depend on
    // whether another was seen.
    const double du = sigma_px * normal(), dv = sigma_px * normal();
    if (!px.row(l).allFinite()) continue;
    // On the image, as a detector reports it (read_view refuses a pixel off the image).
    px(l, 0) = std::clamp(px(l, 0) + du, -0.5, cam.width - 0.5);
    px(l, 1) = std::clamp(px(l, 1) + dv, -0.5, cam.height - 0.5);
  }
  return px;
}

std::string base_pixels_text(const Eigen::MatrixX2d& pixels) {
  std::string out = "# u v: base points as pixels of the depth image\n";
  char line[80];
  for (long l = 0; l < pixels.rows(); ++l) {
    if (pixels.row(l).allFinite()) std::snprintf(line, sizeof line, "%.17g %.17g\n", pixels(l, 0), pixels(l, 1));
    else std::snprintf(line, sizeof line, "nan nan\n");
    out += line;
  }
  return out;
}

}  // namespace mimic
