// `displacement`: R = F + (R1 - R0). The offset is measured on R0 (B's neutral face in F's
// topology) and applied to F (A's face). With `frames`, where the two surfaces are turned
// against each other (a head shape leaning differently), the offset is turned with them: by the
// rotation that best maps R0's neighbourhood of the vertex onto F's (the polar factor of the
// covariance of their edge vectors, as ARAP's local step), over `rings` rings. A frame built
// from one edge would instead follow every tangential wobble of a fitted R0, and turn a 20 mm
// jaw offset by its error.
#include <Eigen/SVD>
#include <algorithm>

#include "mimic/registry.hpp"

namespace mimic {

namespace {

// Per vertex, the rotation taking R0's neighbourhood (vectors to the vertices within `rings`
// rings) onto F's. Identity where the neighbourhood is degenerate.
std::vector<Eigen::Matrix3d> local_rotations(const Mesh& F, const Points& R0, int rings) {
  const auto& m = F.openmesh();
  const Points P = F.positions();
  std::vector<Eigen::Matrix3d> rot(F.n_vertices(), Eigen::Matrix3d::Identity());
  std::vector<int> ring, seen(F.n_vertices(), -1);
  for (auto vh : m.vertices()) {
    const int v = vh.idx();
    ring.assign(1, v);
    seen[v] = v;
    for (size_t begin = 0, r = 0; r < static_cast<size_t>(rings); ++r) {
      const size_t end = ring.size();
      for (size_t i = begin; i < end; ++i)
        for (auto nb : m.vv_range(m.vertex_handle(ring[i])))
          if (seen[nb.idx()] != v) seen[nb.idx()] = v, ring.push_back(nb.idx());
      begin = end;
    }
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int u : ring) S += (R0.row(u) - R0.row(v)).transpose() * (P.row(u) - P.row(v));
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
    if (!(svd.singularValues()(1) > 1e-12 * svd.singularValues()(0))) continue;  // a line or a point
    Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
    if (R.determinant() < 0) {
      Eigen::Matrix3d V = svd.matrixV();
      V.col(2) *= -1;
      R = V * svd.matrixU().transpose();
    }
    rot[v] = R;
  }
  return rot;
}

class Displacement final : public Transfer {
 public:
  explicit Displacement(const Params& p) : frames_(p.get_bool("frames")), rings_(p.get_int("rings")) {
    if (rings_ < 1) throw InputError("displacement: rings must be at least 1");
  }

  void precompute(const Mesh&) override {}

  Points apply(const Mesh& F, const Points& R0, const Points& R1) override {
    Points d = R1 - R0;
    if (frames_) {
      const auto rot = local_rotations(F, R0, rings_);
      for (int v = 0; v < F.n_vertices(); ++v) d.row(v) = (rot[v] * d.row(v).transpose()).transpose();
    }
    return F.positions() + d;
  }

 private:
  bool frames_;
  int rings_;
};

}  // namespace

StrategyInfo<Transfer> displacement_info() {
  return {"displacement",
          "F + (R1 - R0), each offset turned by the local rotation from R0 to F",
          {{"frames", ParamType::Bool, "false",
            "turn each offset by the rotation that maps R0's neighbourhood of the vertex onto F's "
            "(false: add it as it is, right when A and B face the same way, as blendshape offsets do)"},
           {"rings", ParamType::Int, "3", "size of that neighbourhood, in rings of neighbours"}},
          [](const Params& p) { return std::make_unique<Displacement>(p); }};
}

}  // namespace mimic
