// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
#include "mimic/geometry/mesh.hpp"

#include <algorithm>
#include <cmath>

#include <limits>
#include <stdexcept>

namespace mimic {

namespace {
inline Vec3 to_eigen(const OpenMesh::Vec3d& p) { return Vec3(p[0], p[1], p[2]); }
}  // namespace

Mesh::Mesh() { add_properties(); }

Mesh::Mesh(TriMesh mesh) : m_(std::move(mesh)) {
  add_properties();
  for (auto vh : m_.vertices()) m_.property(rest_, vh) = m_.point(vh);
  m_.update_normals();
}

// OpenMesh copies properties with the mesh, but the handles must be looked up again by name.
Mesh::Mesh(const Mesh& other) : m_(other.m_) { add_properties(); }

Mesh& Mesh::operator=(const Mesh& other) {
  if (this != &other) {
    m_ = other.m_;
    add_properties();
  }
  return *this;
}

void Mesh::add_properties() {
  auto get_or_add = [this](auto& h, const char* name, auto init) {
    if (!m_.get_property_handle(h, name)) {
      m_.add_property(h, name);
      for (auto vh : m_.vertices()) m_.property(h, vh) = init;
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  get_or_add(rest_, "mimic:rest", OpenMesh::Vec3d(0, 0, 0));
  get_or_add(target_, "mimic:constraint_target", OpenMesh::Vec3d(nan, nan, nan));
  get_or_add(weight_, "mimic:constraint_weight", 0.0);
  get_or_add(base_, "mimic:base_id", -1);
}

Vec3 Mesh::position(int v) const { return to_eigen(m_.point(m_.vertex_handle(v))); }
Vec3 Mesh::rest(int v) const { return to_eigen(m_.property(rest_, m_.vertex_handle(v))); }
Vec3 Mesh::normal(int v) const { return to_eigen(m_.normal(m_.vertex_handle(v))); }
bool Mesh::is_boundary(int v) const { return m_.is_boundary(m_.vertex_handle(v)); }

Points Mesh::positions() const {
  Points p(n_vertices(), 3);
  for (auto vh : m_.vertices()) p.row(vh.idx()) = to_eigen(m_.point(vh)).transpose();
  return p;
}

Points Mesh::rest_positions() const {
  Points p(n_vertices(), 3);
  for (auto vh : m_.vertices()) p.row(vh.idx()) = to_eigen(m_.property(rest_, vh)).transpose();
  return p;
}

void Mesh::set_positions(const Points& p) {
  for (auto vh : m_.vertices()) {
    const int i = vh.idx();
    m_.set_point(vh, OpenMesh::Vec3d(p(i, 0), p(i, 1), p(i, 2)));
  }
  m_.update_normals();
}

Mesh Mesh::at_rest(const Points& p) const {
  Mesh out = *this;
  out.set_positions(p);
  for (auto vh : out.m_.vertices()) out.m_.property(out.rest_, vh) = out.m_.point(vh);
  return out;
}

Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> Mesh::faces() const {
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> f(n_faces(), 3);
  for (auto fh : m_.faces()) {
    int c = 0;
    for (auto vh : fh.vertices()) f(fh.idx(), c++) = vh.idx();
  }
  return f;
}

Vec3 Mesh::constraint_target(int v) const {
  return to_eigen(m_.property(target_, m_.vertex_handle(v)));
}
double Mesh::constraint_weight(int v) const { return m_.property(weight_, m_.vertex_handle(v)); }

void Mesh::set_constraint(int v, const Vec3& t, double w) {
  auto vh = m_.vertex_handle(v);
  m_.property(target_, vh) = OpenMesh::Vec3d(t.x(), t.y(), t.z());
  m_.property(weight_, vh) = w;
}

void Mesh::clear_constraints() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto vh : m_.vertices()) {
    m_.property(target_, vh) = OpenMesh::Vec3d(nan, nan, nan);
    m_.property(weight_, vh) = 0.0;
  }
}

int Mesh::base_id(int v) const { return m_.property(base_, m_.vertex_handle(v)); }
void Mesh::set_base_id(int v, int l) { m_.property(base_, m_.vertex_handle(v)) = l; }

std::vector<int> Mesh::neighbourhood(int v, int rings) const {
  std::vector<int> out{v};
  for (size_t begin = 0, r = 0; r < static_cast<size_t>(std::max(rings, 0)); ++r) {
    const size_t end = out.size();
    for (size_t i = begin; i < end; ++i)
      for (auto nb : m_.vv_range(m_.vertex_handle(out[i])))
        if (std::find(out.begin(), out.end(), nb.idx()) == out.end()) out.push_back(nb.idx());
    begin = end;
  }
  return out;
}

double Mesh::mean_edge_length() const {
  double sum = 0.0;
  for (auto eh : m_.edges()) sum += m_.calc_edge_length(eh);
  return m_.n_edges() ? sum / static_cast<double>(m_.n_edges()) : 0.0;
}

// S = (I + W) / 2, W the one-ring mean, so S^N = ((1 + W) / 2)^N. With W = cos θ on each of its
// eigenvectors, that is cos^2N(θ/2) = 4^-N [C(2N, N) + 2 Σ_j C(2N, N - j) cos jθ], j = 1..N: an
// exact expansion in the Chebyshev polynomials T_j(W), whose coefficients fall off like
// exp(-j²/N). Past j ≈ 4 sqrt(N) they add up to less than 1e-7, so about 55 one-ring means do
// the work of N = 200 rounds (10 edges), by T_{j+1}(W) x = 2 W T_j(W) x - T_{j-1}(W) x.
LowPass::LowPass(const Mesh& mesh, double edges) : rounds_(static_cast<int>(std::lround(2.0 * edges * edges))) {
  first_.assign(1, 0);
  for (auto vh : mesh.openmesh().vertices()) {
    for (auto nb : mesh.openmesh().vv_range(vh)) ring_.push_back(nb.idx());
    first_.push_back(static_cast<int>(ring_.size()));
  }
  if (rounds_ <= 0) return;
  const int N = rounds_;
  auto coefficient = [N](int j) {
    const double log_c = std::lgamma(2.0 * N + 1) - std::lgamma(N - j + 1.0) - std::lgamma(N + j + 1.0) - 2.0 * N * std::log(2.0);
    return (j == 0 ? 1.0 : 2.0) * std::exp(log_c);
  };
  double tail = 1.0;  // the coefficients sum to 1 (S^N keeps a constant)
  for (int j = 0; j <= N && tail > 1e-7; ++j) c_.push_back(coefficient(j)), tail -= c_.back();
  double sum = 0;
  for (double c : c_) sum += c;
  for (double& c : c_) c /= sum;  // what is cut off goes back into the kept ones: a constant stays
}

void LowPass::ring_mean(const Points& x, Points& out) const {
  const int n = static_cast<int>(first_.size()) - 1;
  for (int v = 0; v < n; ++v) {
    const int b = first_[v], e = first_[v + 1];
    if (b == e) {
      out.row(v) = x.row(v);  // no neighbours: its own mean
      continue;
    }
    double sx = 0, sy = 0, sz = 0;
    for (int k = b; k < e; ++k) {
      const double* u = x.data() + 3 * ring_[k];
      sx += u[0], sy += u[1], sz += u[2];
    }
    const double h = 1.0 / (e - b);
    out(v, 0) = h * sx, out(v, 1) = h * sy, out(v, 2) = h * sz;
  }
}

Points LowPass::apply(const Points& d) const {
  if (d.rows() != static_cast<int>(first_.size()) - 1) throw std::invalid_argument("LowPass: one row per vertex is needed");
  if (c_.empty()) return d;
  Points prev = d, cur(d.rows(), 3), next(d.rows(), 3);
  Points y = c_[0] * d;
  if (c_.size() == 1) return y;
  ring_mean(prev, cur);
  y += c_[1] * cur;
  for (size_t j = 2; j < c_.size(); ++j) {
    ring_mean(cur, next);
    next = 2.0 * next - prev;
    y += c_[j] * next;
    prev.swap(cur);
    cur.swap(next);
  }
  return y;
}

}  // namespace mimic
