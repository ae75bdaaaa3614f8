#include "mimic/mesh.hpp"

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

Points Mesh::low_pass(Points d, double edges) const {
  if (d.rows() != n_vertices()) throw std::invalid_argument("low_pass: one row per vertex is needed");
  const int rounds = static_cast<int>(std::lround(2.0 * edges * edges));
  if (rounds <= 0) return d;
  std::vector<std::vector<int>> ring(n_vertices());
  for (auto vh : m_.vertices())
    for (auto nb : m_.vv_range(vh)) ring[vh.idx()].push_back(nb.idx());
  Points next(d.rows(), 3);
  for (int r = 0; r < rounds; ++r) {
    for (int v = 0; v < n_vertices(); ++v) {
      if (ring[v].empty()) {
        next.row(v) = d.row(v);
        continue;
      }
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (int u : ring[v]) mean += d.row(u);
      next.row(v) = 0.5 * d.row(v) + 0.5 * mean / static_cast<double>(ring[v].size());
    }
    d.swap(next);
  }
  return d;
}

}  // namespace mimic
