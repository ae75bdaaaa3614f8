#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// The mesh facade: one OpenMesh triangle mesh (double precision) plus the named per-vertex
// properties that several components must see. Strategies keep their own scratch elsewhere.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Utils/PropertyManager.hh>
#include <string>

#include "mimic/core/types.hpp"

namespace mimic {

struct MeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

class Mesh {
 public:
  Mesh();
  // Takes ownership of `mesh`; the current positions become the rest positions.
  explicit Mesh(TriMesh mesh);
  Mesh(const Mesh& other);
  Mesh& operator=(const Mesh& other);

  int n_vertices() const { return static_cast<int>(m_.n_vertices()); }
  int n_faces() const { return static_cast<int>(m_.n_faces()); }

  Vec3 position(int v) const;
  Vec3 rest(int v) const;    // position in F, before any deformation
  Vec3 normal(int v) const;  // unit area-weighted vertex normal of the current shape
  bool is_boundary(int v) const;

  Points positions() const;       // #V by 3
  Points rest_positions() const;  // #V by 3
  // Moves the vertices (#V by 3) and recomputes normals.
  void set_positions(const Points& p);
  // A copy with its vertices at `p` (#V by 3), which are also its rest positions.
  Mesh at_rest(const Points& p) const;
  // Triangles as vertex ids, #F by 3.
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces() const;

  // Per-vertex state the scheduler writes for observers and writers to read:
  // the constraint target of the last iteration (NaN where none), its weight (0 where none)
  // and the base-point index l carried by a vertex (-1 where none).
  Vec3 constraint_target(int v) const;
  double constraint_weight(int v) const;
  void set_constraint(int v, const Vec3& target, double weight);
  void clear_constraints();
  int base_id(int v) const;
  void set_base_id(int v, int l);

  double mean_edge_length() const;
  // v and the vertices within `rings` rings of it (edge hops), v first, nearer rings before
  // farther ones.
  std::vector<int> neighbourhood(int v, int rings) const;


  const TriMesh& openmesh() const { return m_; }

 private:
  void add_properties();
  TriMesh m_;
  OpenMesh::VPropHandleT<OpenMesh::Vec3d> rest_, target_;
  OpenMesh::VPropHandleT<double> weight_;
  OpenMesh::VPropHandleT<int> base_;
};

// Per-vertex values (#V by 3) averaged over a spot about `edges` edges across: S^N with
// N = round(2 edges^2), S putting each value halfway to its one-ring mean (a Gaussian-like
// kernel on the mesh's connectivity). A constant field stays as it is, up to rounding. Built
// once per mesh, applied per call: a video's frames apply the same one.
class LowPass {
 public:
  LowPass() = default;
  LowPass(const Mesh& mesh, double edges);
  int rounds() const { return rounds_; }  // N
  int terms() const { return static_cast<int>(c_.size()); }  // one-ring means an apply costs
  // `values` must have one row per vertex of the mesh it was built on.
  Points apply(const Points& values) const;

 private:
  int rounds_ = 0;
  std::vector<int> first_, ring_;  // vertex v's one-ring: ring_[first_[v] .. first_[v + 1])
  std::vector<double> c_;          // S^N in Chebyshev polynomials of the one-ring mean
  void ring_mean(const Points& x, Points& out) const;
};

}  // namespace mimic
