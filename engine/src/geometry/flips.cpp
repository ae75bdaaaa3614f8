// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This file: triangles that turned over.
#include "mimic/geometry/flips.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>

#include "geometry/crossings_detail.hpp"

namespace mimic {

using geometry_detail::check_faces;
using geometry_detail::corners;

namespace {

// The normal scaled by twice the area; none when the triangle has collapsed (height at most
// `ratio` times its longest edge: |n| = longest edge * height).
std::optional<Vec3> area_normal(const std::array<Vec3, 3>& t, double ratio) {
  const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double longest2 =
      std::max({(t[1] - t[0]).squaredNorm(), (t[2] - t[1]).squaredNorm(), (t[0] - t[2]).squaredNorm()});
  if (n.norm() <= ratio * longest2) return std::nullopt;
  return n;
}

}  // namespace

std::vector<int> flipped_triangles(const Triangles& faces, const Points& F, const Points& R,
                                   const FlipOptions& options) {
  if (F.rows() != R.rows())
    throw std::invalid_argument("position sets differ in size: " + std::to_string(F.rows()) + " and " +
                                std::to_string(R.rows()) + " vertices");
  check_faces(faces, F);
  std::vector<int> ids;
  for (int f = 0; f < static_cast<int>(faces.rows()); ++f) {
    const auto nf = area_normal(corners(faces, F, f), options.collapse_ratio);
    if (!nf) continue;
    const auto nr = area_normal(corners(faces, R, f), options.collapse_ratio);
    if (!nr || nf->dot(*nr) < 0) ids.push_back(f);
  }
  return ids;
}

}  // namespace mimic
