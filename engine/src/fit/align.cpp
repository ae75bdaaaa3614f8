// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
#include "mimic/fit/align.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "mimic/core/error.hpp"
#include "mimic/geometry/point_index.hpp"

namespace mimic {

Similarity umeyama(const Points& src, const Points& dst, bool with_scale, const Eigen::VectorXd* weights) {
  const long n = src.rows();
  Eigen::VectorXd w = weights ? *weights : Eigen::VectorXd::Ones(n);
  const double W = w.sum();
  const Vec3 ms = (src.transpose() * w) / W, md = (dst.transpose() * w) / W;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double var = 0.0;
  for (long i = 0; i < n; ++i) {
    const Vec3 a = src.row(i).transpose() - ms, b = dst.row(i).transpose() - md;
    C += w[i] * b * a.transpose();
    var += w[i] * a.squaredNorm();
  }
  C /= W;
  var /= W;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;  // no reflection
  Similarity T;
  T.rotation = svd.matrixU() * S * svd.matrixV().transpose();
  T.scale = with_scale && var > 0 ? (svd.singularValues().asDiagonal() * S).trace() / var : 1.0;
  T.translation = md - T.scale * T.rotation * ms;
  return T;
}

namespace {

Eigen::VectorXd residuals(const Similarity& T, const Points& src, const Points& dst) {
  Eigen::VectorXd r(src.rows());
  for (long i = 0; i < src.rows(); ++i) r[i] = (T.apply(src.row(i).transpose()) - dst.row(i).transpose()).norm();
  return r;
}

double median(Eigen::VectorXd v) {
  std::sort(v.data(), v.data() + v.size());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double rms_of(const Eigen::VectorXd& r, const std::vector<char>* mask = nullptr) {
  double s = 0;
  int n = 0;
  for (long i = 0; i < r.size(); ++i)
    if (!mask || (*mask)[i]) s += r[i] * r[i], ++n;
  return n ? std::sqrt(s / n) : 0.0;
}

}  // namespace

double residual_rms(const Similarity& S, const Points& src, const Points& dst) { return rms_of(residuals(S, src, dst)); }

AlignmentReport align_base_points(const Points& target, const Points& reference, const std::string& method,
                                  double inlier_ratio, bool robust) {
  if (method != "none" && method != "rigid" && method != "similarity")
    throw InputError("unknown alignment '" + method + "' (valid: none, rigid, similarity)");
  AlignmentReport rep;
  rep.method = method;
  rep.pairs = rep.inliers = static_cast<int>(target.rows());
  rep.rms_before = rms_of(residuals(Similarity{}, target, reference));
  rep.rms_after = rep.rms_before;
  if (method == "none") return rep;
  const bool scale = method == "similarity";
  const long n = target.rows();
  if (n < 3) throw InputError("alignment needs at least 3 base points");

  // RANSAC over triples; the score is the median residual (LMedS), which needs no threshold.
  Similarity best = umeyama(target, reference, scale);
  double best_med = median(residuals(best, target, reference));
  std::mt19937 rng(12345);
  std::uniform_int_distribution<long> pick(0, n - 1);
  if (!robust) {
    rep.transform = best;
    rep.rms_after = rms_of(residuals(best, target, reference));
    return rep;
  }
  const int trials = n > 3 ? 200 : 0;
  for (int t = 0; t < trials; ++t) {
    long a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    Points s(3, 3), d(3, 3);
    s << target.row(a), target.row(b), target.row(c);
    d << reference.row(a), reference.row(b), reference.row(c);
    const Vec3 u = (s.row(1) - s.row(0)).transpose(), v = (s.row(2) - s.row(0)).transpose();
    if (u.cross(v).norm() < 1e-9 * u.squaredNorm()) continue;
    const Similarity T = umeyama(s, d, scale);
    const double med = median(residuals(T, target, reference));
    if (med < best_med) best_med = med, best = T;
  }
  // Trimmed refit: pairs within inlier_ratio times the median (plus a floor for exact data).
  std::vector<char> in(n, 0);
  for (int round = 0; round < 3; ++round) {
    const Eigen::VectorXd r = residuals(best, target, reference);
    const double cut = inlier_ratio * std::max(median(r), 1e-12);
    int count = 0;
    for (long i = 0; i < n; ++i) count += in[i] = r[i] <= cut;
    if (count < 3) break;
    Eigen::VectorXd w(n);
    for (long i = 0; i < n; ++i) w[i] = in[i] ? 1.0 : 0.0;
    best = umeyama(target, reference, scale, &w);
    rep.inliers = count;
  }
  rep.transform = best;
  const Eigen::VectorXd r = residuals(best, target, reference);
  rep.rms_after = rms_of(r, &in);
  return rep;
}

Similarity compose(const Similarity& a, const Similarity& b) {
  Similarity c;
  c.scale = b.scale * a.scale;
  c.rotation = b.rotation * a.rotation;
  c.translation = b.scale * b.rotation * a.translation + b.translation;
  return c;
}

Similarity icp_refine(const Points& moving, const Points& fixed, int iterations, double keep) {
  Similarity total;
  if (iterations <= 0 || moving.rows() < 3 || fixed.rows() < 3) return total;
  const PointIndex index(fixed);
  Points X = moving;
  const long n = X.rows();
  std::vector<int> nearest(n);
  std::vector<double> dist(n);
  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      double d = 0;
      nearest[i] = index.nearest(X.row(i).transpose(), std::numeric_limits<double>::infinity(), &d);
      dist[i] = d;
    }
    std::vector<double> sorted = dist;
    const long m = std::max<long>(3, static_cast<long>(keep * n));
    std::nth_element(sorted.begin(), sorted.begin() + (m - 1), sorted.end());
    const double cut = sorted[m - 1];
    Points src(m, 3), dst(m, 3);
    long k = 0;
    for (long i = 0; i < n && k < m; ++i)
      if (dist[i] <= cut) src.row(k) = X.row(i), dst.row(k) = fixed.row(nearest[i]), ++k;
    const Similarity step = mimic::umeyama(Points(src.topRows(k)), Points(dst.topRows(k)), false);
    for (long i = 0; i < n; ++i) X.row(i) = step.apply(X.row(i).transpose()).transpose();
    total = compose(total, step);
  }
  return total;
}

Similarity icp_point_to_plane(const Points& moving, const Target& fixed, int iterations, double keep, double tol) {
  Similarity total;
  const long n = moving.rows();
  if (iterations <= 0 || n < 6 || fixed.size() < 6) return total;
  Points X = moving;
  std::vector<int> nearest(n);
  Eigen::VectorXd r(n);  // signed residual along the fixed normal, of the pairs off the border
  keep = std::clamp(keep, 0.0, 1.0);
  for (int it = 0; it < iterations; ++it) {
    // Each step turns about the moving points' current centroid c, which keeps the 6 by 6
    // system well scaled and bounds how far the step moves a point by |w| radius + |t|.
    const Vec3 c = X.colwise().mean().transpose();
    double radius = 0;
    for (long i = 0; i < n; ++i) radius = std::max(radius, (X.row(i).transpose() - c).norm());
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
      const Vec3 x = X.row(i).transpose();
      const int j = fixed.index().nearest(x, std::numeric_limits<double>::infinity());
      const bool ok = j >= 0 && (fixed.on_border.empty() || !fixed.on_border[j]);
      nearest[i] = ok ? j : -1;
      r[i] = ok ? (x - fixed.points.row(j).transpose()).dot(fixed.normals.row(j).transpose()) : 0.0;
    }
    std::vector<double> sorted;  // the residuals of the pairs off the border
    for (long i = 0; i < n; ++i)
      if (nearest[i] >= 0) sorted.push_back(std::abs(r[i]));
    const long m = std::min<long>(sorted.size(), std::max<long>(6, static_cast<long>(keep * sorted.size())));
    if (m < 6) break;  // too few pairs to fix a rigid motion
    std::nth_element(sorted.begin(), sorted.begin() + (m - 1), sorted.end());
    const double cut = sorted[m - 1];
    // Residual n.(x + w x x + t - p) for a small rotation w and translation t: linear in (w, t).
    Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (long i = 0; i < n; ++i) {
      if (nearest[i] < 0 || std::abs(r[i]) > cut) continue;
      const Vec3 x = X.row(i).transpose() - c, nrm = fixed.normals.row(nearest[i]).transpose();
      Eigen::Matrix<double, 6, 1> a;
      a << x.cross(nrm), nrm;
      AtA += a * a.transpose();
      Atb -= a * r[i];
    }
    const Eigen::Matrix<double, 6, 1> sol = AtA.ldlt().solve(Atb);
    if (!sol.allFinite()) break;
    const Vec3 w = sol.head<3>();
    Similarity step;
    if (w.norm() > 0) step.rotation = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.translation = c - step.rotation * c + sol.tail<3>();  // turn about c, then shift
    for (long i = 0; i < n; ++i) X.row(i) = step.apply(X.row(i).transpose()).transpose();
    total = compose(total, step);
    if (w.norm() * radius + sol.tail<3>().norm() < tol) break;
  }
  return total;
}

}  // namespace mimic
