// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
#include "mimic/depth/depth_flow.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "mimic/geometry/point_index.hpp"

namespace mimic {

DepthFlow::Weights DepthFlow::weigh(const Points& X, const Points& nodes, double sigma) {
  const PointIndex index(nodes);
  Weights out;
  out.start.push_back(0);
  std::vector<int> ids;
  std::vector<double> d;
  for (int i = 0; i < X.rows(); ++i) {
    index.radius(X.row(i).transpose(), 2 * sigma, ids, d);
    double sum = 0;
    for (double di : d) sum += std::exp(-0.5 * di * di / (sigma * sigma));
    for (size_t k = 0; k < ids.size(); ++k)
      out.node.push_back(ids[k]), out.w.push_back(std::exp(-0.5 * d[k] * d[k] / (sigma * sigma)) / sum);
    out.start.push_back(static_cast<int>(out.node.size()));
  }
  return out;
}

DepthFlow::DepthFlow(const Points& R0, const Target& neutral, double reach, DepthFlowOptions options)
    : opt_(options), reach_(reach), robust_(std::max(2 * neutral.spacing(), 1e-12)), R0_(R0) {
  if (!(opt_.spacing > 0) || opt_.rounds < 1 || !(opt_.prior > 0)) throw std::logic_error("DepthFlow: bad options");
  // Nodes: R0's vertices the neutral view sees, no two nearer than `spacing` (greedy, in
  // vertex order, so the same mesh always gets the same nodes).
  const PointIndex seen(neutral.points);
  std::vector<Vec3> picked;
  {
    std::vector<int> cand;
    for (int v = 0; v < R0.rows(); ++v)
      if (seen.nearest(R0.row(v).transpose(), reach) >= 0) cand.push_back(v);
    for (int v : cand) {
      const Vec3 p = R0.row(v).transpose();
      bool near = false;
      for (const Vec3& q : picked)
        if ((p - q).squaredNorm() < opt_.spacing * opt_.spacing) {
          near = true;
          break;
        }
      if (!near) picked.push_back(p), nodes_.push_back(v);
    }
  }
  if (nodes_.empty()) return;
  Points N(nodes_.size(), 3);
  for (size_t k = 0; k < nodes_.size(); ++k) N.row(k) = R0.row(nodes_[k]);
  // Samples: the neutral view's points near R0, spread evenly by index (the view is a pixel grid).
  const PointIndex mesh(R0);
  std::vector<int> near;
  for (int j = 0; j < neutral.size(); ++j)
    if (mesh.nearest(neutral.points.row(j).transpose(), reach) >= 0) near.push_back(j);
  const size_t every = std::max<size_t>(1, (near.size() + opt_.max_samples - 1) / opt_.max_samples);
  std::vector<int> use;
  for (size_t k = 0; k < near.size(); k += every) use.push_back(near[k]);
  samples_.resize(use.size(), 3);
  sample_normals_.resize(use.size(), 3);
  for (size_t k = 0; k < use.size(); ++k)
    samples_.row(k) = neutral.points.row(use[k]), sample_normals_.row(k) = neutral.normals.row(use[k]);
  at_samples_ = weigh(samples_, N, opt_.spacing);
  at_vertices_ = weigh(R0, N, opt_.spacing);
  mass_.assign(nodes_.size(), 0.0);
  for (size_t i = 0; i < at_samples_.node.size(); ++i) mass_[at_samples_.node[i]] += at_samples_.w[i];
}

Points DepthFlow::correction(const Points& R1, const Points& normals, const Target& T) const {
  Points out = Points::Zero(R1.rows(), 3);
  if (empty() || T.size() == 0) return out;
  const int K = nodes();
  std::vector<Vec3> t0(K), t(K);
  for (int k = 0; k < K; ++k) t0[k] = t[k] = (R1.row(nodes_[k]) - R0_.row(nodes_[k])).transpose();
  const PointIndex& index = T.index();
  std::vector<Eigen::Matrix3d> A(K);
  std::vector<Vec3> b(K);
  const int S = static_cast<int>(samples_.rows());
  std::vector<double> residual(S);
  std::vector<char> found(S);
  std::vector<double> weight(S);
  for (int round = 0; round < opt_.rounds; ++round) {
    // Each sample's nearest point in the frame, in parallel; then the sums, in order (the same
    // result on any number of threads).
#pragma omp parallel for schedule(static) if (S > 1024)
    for (int i = 0; i < S; ++i) {
      const int s0 = at_samples_.start[i], s1 = at_samples_.start[i + 1];
      found[i] = 0;
      if (s0 == s1) continue;
      Vec3 x = samples_.row(i).transpose();
      for (int e = s0; e < s1; ++e) x += at_samples_.w[e] * t[at_samples_.node[e]];
      const int q = index.nearest(x, reach_);
      if (q < 0) continue;
      found[i] = 1;
      const Vec3 to_q = T.points.row(q).transpose() - x;
      residual[i] = sample_normals_.row(i).dot(to_q);
      // Cauchy weights: a sample whose nearest point lies a few pixels off is on a part that
      // changed (the mouth that opened, an eye that closed), not a patch that moved.
      weight[i] = 1.0 / (1.0 + to_q.squaredNorm() / (robust_ * robust_));
    }
    for (int k = 0; k < K; ++k) A[k].setZero(), b[k].setZero();
    for (int i = 0; i < S; ++i) {
      if (!found[i]) continue;
      const int s0 = at_samples_.start[i], s1 = at_samples_.start[i + 1];
      const Vec3 n = sample_normals_.row(i).transpose();
      const Eigen::Matrix3d nn = weight[i] * n * n.transpose();
      const Vec3 rn = weight[i] * residual[i] * n;
      for (int e = s0; e < s1; ++e) {
        const int k = at_samples_.node[e];
        A[k] += at_samples_.w[e] * nn;
        b[k] += at_samples_.w[e] * rn;
      }
    }
    for (int k = 0; k < K; ++k) {
      const double lambda = opt_.prior * mass_[k];
      if (!(lambda > 0)) continue;
      const Eigen::Matrix3d M = A[k] + lambda * Eigen::Matrix3d::Identity();
      t[k] += M.ldlt().solve(b[k] - lambda * (t[k] - t0[k]));
    }
  }
#pragma omp parallel for schedule(static)
  for (int v = 0; v < R1.rows(); ++v) {
    Vec3 c = Vec3::Zero();
    for (int e = at_vertices_.start[v]; e < at_vertices_.start[v + 1]; ++e)
      c += at_vertices_.w[e] * (t[at_vertices_.node[e]] - t0[at_vertices_.node[e]]);
    const Vec3 n = normals.row(v).transpose();
    out.row(v) = (c - c.dot(n) * n).transpose();
  }
  return out;
}

SkinSlide::SkinSlide(const Mesh& F, const Points& R0, const Target& neutral, double reach,
                     const DepthFlowOptions& options)
    : flow_(R0, neutral, reach, options),
      normals_(F.n_vertices(), 3),
      low_pass_(F, options.spacing / F.mean_edge_length()) {  // LowPass counts F's own edges
  const Mesh rest = F.at_rest(R0);
  for (int v = 0; v < F.n_vertices(); ++v) normals_.row(v) = rest.normal(v).transpose();
}

Points SkinSlide::offsets(const Points& R1, const Target& T) const {
  return low_pass_.apply(flow_.correction(R1, normals_, T));
}

}  // namespace mimic
