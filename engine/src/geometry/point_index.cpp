// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
#include "mimic/geometry/point_index.hpp"

#include <algorithm>
#include <cmath>
#include <flann/flann.hpp>
#include <limits>

namespace mimic {

namespace {

using Tree = flann::KDTreeSingleIndex<flann::L2<double>>;

// Result sets writing straight into the caller's buffers. FLANN's own batch entry points open an
// OpenMP parallel region per call, which costs more than the query itself; findNeighbors on the
// tree does not. Distances here are squared, as FLANN's L2 works.
class RadiusSet final : public flann::ResultSet<double> {
 public:
  RadiusSet(double r2, std::vector<std::pair<double, int>>& out) : r2_(r2), out_(out) {}
  bool full() const override { return true; }
  void addPoint(double d2, size_t i) override {
    if (d2 <= r2_) out_.emplace_back(d2, static_cast<int>(i));
  }
  double worstDist() const override { return r2_; }

 private:
  double r2_;
  std::vector<std::pair<double, int>>& out_;
};

class KnnSet final : public flann::ResultSet<double> {
 public:
  KnnSet(size_t k, double bound2, std::vector<std::pair<double, int>>& out) : k_(k), bound2_(bound2), out_(out) {}
  bool full() const override { return out_.size() == k_; }
  void addPoint(double d2, size_t i) override {
    if (d2 > worstDist()) return;
    if (out_.size() == k_) out_.pop_back();
    const std::pair<double, int> e(d2, static_cast<int>(i));
    out_.insert(std::upper_bound(out_.begin(), out_.end(), e), e);
  }
  double worstDist() const override { return out_.size() == k_ ? out_.back().first : bound2_; }

 private:
  size_t k_;
  double bound2_;
  std::vector<std::pair<double, int>>& out_;
};

void unpack(std::vector<std::pair<double, int>>& found, std::vector<int>& ids, std::vector<double>& dists) {
  ids.resize(found.size());
  dists.resize(found.size());
  for (size_t i = 0; i < found.size(); ++i) ids[i] = found[i].second, dists[i] = std::sqrt(found[i].first);
}

}  // namespace

struct PointIndex::Impl {
  std::vector<double> data;  // row-major copy that FLANN's matrix points into
  std::unique_ptr<Tree> tree;
  flann::SearchParams params{flann::FLANN_CHECKS_UNLIMITED, 0.0f, true};  // exact search

  explicit Impl(const Points& p) : data(p.data(), p.data() + p.size()) {
    tree = std::make_unique<Tree>(flann::Matrix<double>(data.data(), p.rows(), 3), flann::KDTreeSingleIndexParams(10));
    tree->buildIndex();
  }
};

PointIndex::PointIndex() = default;
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

PointIndex::PointIndex(const Points& points) {
  if (points.rows() > 0) impl_ = std::make_unique<Impl>(points);
}

int PointIndex::size() const { return impl_ ? static_cast<int>(impl_->data.size() / 3) : 0; }

int PointIndex::nearest(const Vec3& q, double max_dist, double* dist) const {
  if (!impl_) return -1;
  thread_local std::vector<std::pair<double, int>> found;
  found.clear();
  const double bound2 = std::isfinite(max_dist) ? max_dist * max_dist : std::numeric_limits<double>::max();
  KnnSet set(1, bound2, found);
  impl_->tree->findNeighbors(set, q.data(), impl_->params);
  if (found.empty() || found[0].first > bound2) return -1;
  if (dist) *dist = std::sqrt(found[0].first);
  return found[0].second;
}

void PointIndex::knn(const Vec3& q, int k, std::vector<int>& ids, std::vector<double>& dists) const {
  ids.clear();
  dists.clear();
  if (!impl_ || k <= 0) return;
  thread_local std::vector<std::pair<double, int>> found;
  found.clear();
  KnnSet set(static_cast<size_t>(std::min(k, size())), std::numeric_limits<double>::max(), found);
  impl_->tree->findNeighbors(set, q.data(), impl_->params);
  unpack(found, ids, dists);
}

void PointIndex::radius(const Vec3& q, double r, std::vector<int>& ids, std::vector<double>& dists) const {
  ids.clear();
  dists.clear();
  if (!impl_ || !(r >= 0)) return;
  thread_local std::vector<std::pair<double, int>> found;
  found.clear();
  RadiusSet set(r * r, found);  // the one place the squared radius appears
  impl_->tree->findNeighbors(set, q.data(), impl_->params);
  std::sort(found.begin(), found.end());
  unpack(found, ids, dists);
}

}  // namespace mimic
