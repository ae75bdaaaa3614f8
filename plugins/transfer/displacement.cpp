// `displacement`: R = F + (R1 - R0), each vertex's offset carried in local frames. The offset is
// measured on R0 (B's neutral face in F's topology) and must be applied to F (A's face): where
// the two surfaces are oriented differently, a raw offset would point the wrong way, so it is
// expressed in R0's frame at the vertex (normal, and the first edge projected to the tangent
// plane) and re-expressed in F's frame at the same vertex.
#include "mimic/registry.hpp"

namespace mimic {

namespace {

// Rows: tangent, bitangent, normal of each vertex of `mesh` at its current shape.
std::vector<Eigen::Matrix3d> vertex_frames(const Mesh& mesh) {
  const auto& m = mesh.openmesh();
  std::vector<Eigen::Matrix3d> frames(mesh.n_vertices(), Eigen::Matrix3d::Identity());
  for (auto vh : m.vertices()) {
    const Vec3 n = mesh.normal(vh.idx());
    if (!(n.squaredNorm() > 0.5)) continue;  // isolated or degenerate: identity
    const auto heh = m.halfedge_handle(vh);
    if (!heh.is_valid()) continue;
    Vec3 t = mesh.position(m.to_vertex_handle(heh).idx()) - mesh.position(vh.idx());
    t -= t.dot(n) * n;
    if (!(t.norm() > 0)) continue;
    t.normalize();
    frames[vh.idx()].row(0) = t.transpose();
    frames[vh.idx()].row(1) = n.cross(t).transpose();
    frames[vh.idx()].row(2) = n.transpose();
  }
  return frames;
}

class Displacement final : public Transfer {
 public:
  explicit Displacement(const Params& p) : frames_(p.get_bool("frames")) {}

  void precompute(const Mesh& F) override {
    if (frames_) frames_F_ = vertex_frames(F);
  }

  Points apply(const Mesh& F, const Points& R0, const Points& R1) override {
    const Points P = F.positions();
    Points d = R1 - R0;
    if (frames_) {
      Mesh shape0 = F;
      shape0.set_positions(R0);
      const auto frames0 = vertex_frames(shape0);
      for (int v = 0; v < F.n_vertices(); ++v)
        d.row(v) = (frames_F_[v].transpose() * (frames0[v] * d.row(v).transpose())).transpose();
    }
    return P + d;
  }

 private:
  bool frames_;
  std::vector<Eigen::Matrix3d> frames_F_;
};

}  // namespace

StrategyInfo<Transfer> displacement_info() {
  return {"displacement",
          "F + (R1 - R0), each offset carried from R0's local frame to F's",
          {{"frames", ParamType::Bool, "true",
            "rotate each offset from R0's vertex frame into F's (false: add it as it is)"}},
          [](const Params& p) { return std::make_unique<Displacement>(p); }};
}

}  // namespace mimic
