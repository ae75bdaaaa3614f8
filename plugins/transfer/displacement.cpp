// `displacement`: R = F + (R1 - R0). The offset is measured on R0 (B's neutral face in F's
// topology) and applied to F (A's face). With `frames`, where the two surfaces are turned
// against each other (a head shape leaning differently), the offset is turned with them: by the
// rotation that best maps R0's neighbourhood of the vertex onto F's (the polar factor of the
// covariance of their positions, as ARAP's local step does), over `rings` rings. A frame built
// from one edge would instead follow every tangential wobble of a fitted R0, and turn a 20 mm
// jaw offset by its error.
#include <cmath>

#include "mimic/fit/align.hpp"
#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

// Per vertex, the rotation taking R0's neighbourhood (the vertices within `rings` rings) onto
// F's: the rotation of their rigid Umeyama fit.
std::vector<Eigen::Matrix3d> local_rotations(const Mesh& F, const Points& R0, int rings) {
  const Points P = F.positions();
  std::vector<Eigen::Matrix3d> rot(F.n_vertices());
  for (int v = 0; v < F.n_vertices(); ++v) {
    const std::vector<int> ring = F.neighbourhood(v, rings);
    Points src(ring.size(), 3), dst(ring.size(), 3);
    for (size_t i = 0; i < ring.size(); ++i) src.row(i) = R0.row(ring[i]), dst.row(i) = P.row(ring[i]);
    rot[v] = umeyama(src, dst, false).rotation;
  }
  return rot;
}

class Displacement final : public Transfer {
 public:
  explicit Displacement(const Params& p)
      : frames_(p.get_bool("frames")), rings_(p.get_int("rings")), smooth_(p.get_double("smooth")) {
    if (rings_ < 1) throw InputError("displacement: rings must be at least 1");
    if (!(smooth_ >= 0)) throw InputError("displacement: smooth must not be negative");
  }

  void precompute(const Mesh& F) override { low_pass_ = LowPass(F, smooth_); }

  Points apply(const Mesh& F, const Points& R0, const Points& R1) override {
    Points d = R1 - R0;
    if (frames_) {
      const auto rot = local_rotations(F, R0, rings_);
      for (int v = 0; v < F.n_vertices(); ++v) d.row(v) = (rot[v] * d.row(v).transpose()).transpose();
    }
    // Offsets of a uniform shift or of no change stay as they are (up to rounding).
    if (smooth_ > 0) d = low_pass_.apply(d);
    return F.positions() + d;
  }

 private:
  bool frames_;
  int rings_;
  double smooth_;
  LowPass low_pass_;  // over F, from precompute
};

}  // namespace

StrategyInfo<Transfer> displacement_info() {
  return {"displacement",
          "F + (R1 - R0), each offset turned by the local rotation from R0 to F",
          {{"frames", ParamType::Bool, "false",
            "turn each offset by the rotation that maps R0's neighbourhood of the vertex onto F's "
            "(false: add it as it is, right when A and B face the same way, as blendshape offsets do)"},
           {"rings", ParamType::Int, "3", "size of that neighbourhood, in rings of neighbours"},
           {"smooth", ParamType::Double, "6",
            "low-pass R1 - R0 over about this many mean edge lengths of F (0: none): two fits slide and "
            "pick up depth noise at a finer scale than an expression moves"}},
          [](const Params& p) { return std::make_unique<Displacement>(p); }};
}

}  // namespace mimic
