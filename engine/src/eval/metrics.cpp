// eval: the measures of `mimic eval` and `mimic bench`, defined once.
#include "mimic/eval/metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "mimic/fit/align.hpp"
#include "mimic/core/error.hpp"
#include "geometry/crossings_detail.hpp"

namespace mimic {


// ---- ground-truth error ------------------------------------------------------------------

namespace {

void check_ids(const std::vector<int>& ids, long rows) {
  for (int v : ids)
    if (v < 0 || v >= rows)
      throw std::invalid_argument("vertex id " + std::to_string(v) + " out of range (" + std::to_string(rows) +
                                  " vertices)");
}

void check_same_rows(const Points& R, const Points& G) {
  if (R.rows() != G.rows())
    throw std::invalid_argument("position sets differ in size: " + std::to_string(R.rows()) + " and " +
                                std::to_string(G.rows()) + " vertices");
}

}  // namespace

ErrorStats error_stats(const Points& R, const Points& G, const std::vector<int>* subset) {
  check_same_rows(R, G);
  std::vector<double> d;
  if (subset) {
    check_ids(*subset, R.rows());
    d.reserve(subset->size());
    for (int v : *subset) d.push_back((R.row(v) - G.row(v)).norm());
  } else {
    const Eigen::VectorXd all = (R - G).rowwise().norm();
    d.assign(all.data(), all.data() + all.size());
  }
  ErrorStats s;
  s.count = static_cast<int>(d.size());
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  double sum = 0.0, sum2 = 0.0;
  for (double x : d) sum += x, sum2 += x * x;
  const double n = static_cast<double>(d.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  s.max = d.back();
  const double h = 0.95 * (n - 1.0);
  const size_t lo = static_cast<size_t>(h);
  const size_t hi = std::min(lo + 1, d.size() - 1);
  s.p95 = d[lo] + (h - static_cast<double>(lo)) * (d[hi] - d[lo]);
  return s;
}

Points aligned(const Points& R, const Points& G, const std::vector<int>* fit, Motion motion) {
  check_same_rows(R, G);
  Eigen::VectorXd w;
  if (fit) {
    check_ids(*fit, R.rows());
    if (fit->empty()) return R;  // nothing to fit on
    // Weights select the fitted vertices without copying rows; a repeated id weighs more.
    w = Eigen::VectorXd::Zero(R.rows());
    for (int v : *fit) w[v] += 1.0;
  } else if (R.rows() == 0) {
    return R;
  }
  const Similarity T = umeyama(R, G, motion == Motion::similarity, fit ? &w : nullptr);
  Points moved = R * T.rotation.transpose();
  if (T.scale != 1.0) moved *= T.scale;
  return moved.rowwise() + T.translation.transpose();
}

ErrorStats aligned_error_stats(const Points& R, const Points& G, const std::vector<int>* subset, Motion motion) {
  return error_stats(aligned(R, G, subset, motion), G, subset);
}

std::vector<int> moving_vertices(const Points& F, const Points& G, double threshold) {
  check_same_rows(F, G);
  std::vector<int> ids;
  for (int i = 0; i < static_cast<int>(F.rows()); ++i)
    if ((G.row(i) - F.row(i)).norm() > threshold) ids.push_back(i);
  return ids;
}

// ---- inputs ------------------------------------------------------------------------------

namespace {

std::string face_text(const Triangles& f, int i) {
  return "(" + std::to_string(f(i, 0)) + " " + std::to_string(f(i, 1)) + " " + std::to_string(f(i, 2)) + ")";
}

bool same_cycle(const Triangles& a, const Triangles& b, int i) {
  for (int r = 0; r < 3; ++r)
    if (a(i, 0) == b(i, r) && a(i, 1) == b(i, (r + 1) % 3) && a(i, 2) == b(i, (r + 2) % 3)) return true;
  return false;
}

}  // namespace

void check_same_topology(const Mesh& a, const std::string& a_name, const Mesh& b, const std::string& b_name) {
  const std::string why = " (the meshes must share topology)";
  if (a.n_vertices() != b.n_vertices())
    input_error(b_name, std::to_string(b.n_vertices()) + " vertices, but " + a_name + " has " +
                            std::to_string(a.n_vertices()) + why);
  if (a.n_faces() != b.n_faces())
    input_error(b_name, std::to_string(b.n_faces()) + " triangles, but " + a_name + " has " +
                            std::to_string(a.n_faces()) + why);
  const Triangles fa = a.faces(), fb = b.faces();
  for (int i = 0; i < static_cast<int>(fa.rows()); ++i)
    if (!same_cycle(fa, fb, i))
      input_error(b_name, "triangle " + std::to_string(i) + " is " + face_text(fb, i) + ", but " + face_text(fa, i) +
                              " in " + a_name + why);
}

}  // namespace mimic
