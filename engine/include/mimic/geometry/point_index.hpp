#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// Exact kd-tree queries over a fixed set of 3D points (FLANN underneath; its headers stay in
// point_index.cpp). Radii and distances are plain world units: FLANN's squared radius is
// handled inside, in one place. Queries are const and safe to run from several threads.
#include <memory>
#include <vector>

#include "mimic/core/types.hpp"

namespace mimic {

class PointIndex {
 public:
  PointIndex();
  explicit PointIndex(const Points& points);  // copies `points` (#N by 3)
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  int size() const;
  // Nearest point within `max_dist` (infinity for no bound); -1 if none. `dist` gets its distance.
  int nearest(const Vec3& q, double max_dist, double* dist = nullptr) const;
  // The k nearest points, closest first.
  void knn(const Vec3& q, int k, std::vector<int>& ids, std::vector<double>& dists) const;
  // Every point with |p - q| <= radius, closest first.
  void radius(const Vec3& q, double radius, std::vector<int>& ids, std::vector<double>& dists) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic
