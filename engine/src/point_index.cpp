#include "mimic/point_index.hpp"

#include <cmath>
#include <flann/flann.hpp>
#include <limits>

namespace mimic {

struct PointIndex::Impl {
  std::vector<double> data;  // row-major copy FLANN's matrix points into
  flann::Matrix<double> matrix;
  std::unique_ptr<flann::Index<flann::L2<double>>> index;
  flann::SearchParams params;

  explicit Impl(const Points& p) : data(p.data(), p.data() + p.size()) {
    matrix = flann::Matrix<double>(data.data(), p.rows(), 3);
    index = std::make_unique<flann::Index<flann::L2<double>>>(matrix,
                                                             flann::KDTreeSingleIndexParams(10));
    index->buildIndex();
    // Exact search: FLANN's defaults are approximate.
    params = flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, 0.0f, true);
    params.cores = 1;  // callers parallelise over queries themselves
  }
};

PointIndex::PointIndex() = default;
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

PointIndex::PointIndex(const Points& points) {
  if (points.rows() > 0) impl_ = std::make_unique<Impl>(points);
}

int PointIndex::size() const { return impl_ ? static_cast<int>(impl_->matrix.rows) : 0; }

int PointIndex::nearest(const Vec3& q, double max_dist, double* dist) const {
  std::vector<int> ids;
  std::vector<double> d;
  knn(q, 1, ids, d);
  if (ids.empty() || d[0] > max_dist) return -1;
  if (dist) *dist = d[0];
  return ids[0];
}

void PointIndex::knn(const Vec3& q, int k, std::vector<int>& ids, std::vector<double>& dists) const {
  ids.clear();
  dists.clear();
  if (!impl_ || k <= 0) return;
  k = std::min(k, size());
  double qd[3] = {q.x(), q.y(), q.z()};
  ids.resize(k);
  dists.resize(k);
  flann::Matrix<double> qm(qd, 1, 3);
  flann::Matrix<int> im(ids.data(), 1, k);
  flann::Matrix<double> dm(dists.data(), 1, k);
  impl_->index->knnSearch(qm, im, dm, k, impl_->params);
  for (double& d : dists) d = std::sqrt(d);  // FLANN's L2 is squared
}

void PointIndex::radius(const Vec3& q, double r, std::vector<int>& ids,
                        std::vector<double>& dists) const {
  ids.clear();
  dists.clear();
  if (!impl_ || !(r >= 0)) return;
  double qd[3] = {q.x(), q.y(), q.z()};
  flann::Matrix<double> qm(qd, 1, 3);
  std::vector<std::vector<int>> i2;
  std::vector<std::vector<double>> d2;
  // The one place the squared radius appears.
  impl_->index->radiusSearch(qm, i2, d2, static_cast<float>(r * r), impl_->params);
  ids = std::move(i2[0]);
  dists = std::move(d2[0]);
  for (double& d : dists) d = std::sqrt(d);
}

}  // namespace mimic
