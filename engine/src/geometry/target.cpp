// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
#include "mimic/geometry/target.hpp"

#include <algorithm>

#include <Eigen/Eigenvalues>

namespace mimic {

const PointIndex& Target::index() const {
  std::call_once(*built_, [this] { index_ = PointIndex(points); });
  return index_;
}

double Target::spacing() const {
  const int n = size();
  if (n < 2) return 0.0;
  const int m = std::min(n, 1024);
  std::vector<double> d;
  d.reserve(m);
  std::vector<int> ids;
  std::vector<double> dists;
  for (int s = 0; s < m; ++s) {
    const int j = static_cast<int>(static_cast<long long>(s) * n / m);
    index().knn(points.row(j).transpose(), 2, ids, dists);
    if (dists.size() == 2) d.push_back(dists[1]);
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

void Target::build_index() {
  built_ = std::make_unique<std::once_flag>();
  index();
}

Target Target::renormalised(int k, const Vec3& viewpoint) const {
  Target t;
  t.points = points;
  t.on_border = on_border;
  t.source = source;
  t.estimate_normals(k, viewpoint);
  return t;
}

void Target::estimate_normals(int k, const Vec3& viewpoint) {
  const PointIndex& tree = index();
  normals.resize(size(), 3);
#pragma omp parallel
  {
    std::vector<int> ids;
    std::vector<double> d;
#pragma omp for schedule(static)
    for (int j = 0; j < size(); ++j) {
      const Vec3 q = points.row(j).transpose();
      tree.knn(q, k, ids, d);
      Vec3 mean = Vec3::Zero();
      for (int i : ids) mean += points.row(i).transpose();
      mean /= static_cast<double>(ids.size());
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (int i : ids) {
        const Vec3 e = points.row(i).transpose() - mean;
        C += e * e.transpose();
      }
      Vec3 n = Vec3::UnitZ();
      if (ids.size() >= 3) n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0);
      if (n.dot(viewpoint - q) < 0) n = -n;
      normals.row(j) = n.normalized().transpose();
    }
  }
}

void Target::transform(double s, const Eigen::Matrix3d& R, const Vec3& t) {
  for (int j = 0; j < size(); ++j) {
    points.row(j) = (s * R * points.row(j).transpose() + t).transpose();
    if (normals.rows() == points.rows()) normals.row(j) = (R * normals.row(j).transpose()).transpose();
  }
  built_ = std::make_unique<std::once_flag>();
}

}  // namespace mimic
