#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// The target T: n points q_j with unit normals, in the reference mesh's frame once aligned.
#include <memory>
#include <mutex>
#include <string>

#include "mimic/geometry/point_index.hpp"

namespace mimic {

struct Target {
  Points points;   // #n by 3, world units
  Points normals;  // #n by 3, unit; given, from the depth grid, or estimated
  // Optional per-point flag: 1 where the point lies on a border of the data (a hole edge or the
  // image edge), 0 elsewhere. Empty when unknown.
  std::vector<unsigned char> on_border;
  std::string source;  // file it came from, for messages

  int size() const { return static_cast<int>(points.rows()); }
  // The kd-tree over `points`, built on first use (once, safe from several threads) and again
  // after transform(). Call build_index() after changing `points` by hand.
  const PointIndex& index() const;
  void build_index();
  // The sampling step: the median distance from a point to its nearest neighbour, over up to
  // 1024 points spread through the cloud (deterministic, and plenty for a median); 0 with fewer
  // than 2 points.
  double spacing() const;

  // Estimates normals by PCA over the k nearest points, oriented toward `viewpoint`.
  void estimate_normals(int k = 12, const Vec3& viewpoint = Vec3::Zero());
  // A copy of the points and borders with normals estimated so (a depth camera's noise leaves
  // the pixel grid's normals pointing almost anywhere: a surface to align or slide onto wants
  // k = 40).
  Target renormalised(int k, const Vec3& viewpoint) const;
  // Applies x -> s R x + t to points and R to normals; the index follows on its next use.
  void transform(double s, const Eigen::Matrix3d& R, const Vec3& t);

 private:
  // A frame of a video is read, then moved into F's frame: its kd-tree is wanted only there.
  mutable PointIndex index_;
  mutable std::unique_ptr<std::once_flag> built_ = std::make_unique<std::once_flag>();
};

}  // namespace mimic
