// `deformation_transfer`: Sumner & Popovic 2004. Each triangle's deformation gradient
// S_t = V1 V0^-1 from R0 to R1 (V: two edges and the scaled normal, the "fourth vertex") is
// applied to F's triangle, and the positions that best take those gradients are found by one
// sparse Poisson solve:  min_x  sum_t A_t |G_t x - S_t P_t|^2 + eps^2 |x - (F + R1 - R0)|^2,
// G_t the gradient on F's triangle t, A_t its area, P_t the projector onto its plane. The
// system matrix G^T A G + eps^2 I is F's cotangent Laplacian plus a small diagonal: factored
// once in precompute. The small eps term fixes the translation the gradients cannot see.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <stdexcept>

#include "mimic/strategy/registry.hpp"

namespace mimic {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

Eigen::Matrix3d frame(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, n = e1.cross(e2);
  Eigen::Matrix3d V;
  V << e1, e2, n / std::sqrt(std::max(n.norm(), 1e-300));
  return V;
}

class DeformationTransfer final : public Transfer {
 public:
  explicit DeformationTransfer(const Params& p) : eps_(p.get_double("anchor")) {
    if (!(eps_ > 0)) throw InputError("deformation_transfer: 'anchor' must be positive");
  }

  void precompute(const Mesh& F) override {
    faces_ = F.faces();
    const Points P = F.positions();
    const int nt = static_cast<int>(faces_.rows()), nv = F.n_vertices();
    std::vector<Eigen::Triplet<double>> g;
    g.reserve(9 * nt);
    area_.resize(nt);
    proj_.resize(nt);
    for (int t = 0; t < nt; ++t) {
      const Vec3 x[3] = {P.row(faces_(t, 0)).transpose(), P.row(faces_(t, 1)).transpose(),
                         P.row(faces_(t, 2)).transpose()};
      const Vec3 cr = (x[1] - x[0]).cross(x[2] - x[0]);
      const double a2 = cr.norm();
      area_[t] = 0.5 * a2;
      if (!(a2 > 1e-300)) {  // degenerate in F: no gradient to keep
        area_[t] = 0;
        proj_[t].setZero();
        continue;
      }
      const Vec3 n = cr / a2;
      proj_[t] = Eigen::Matrix3d::Identity() - n * n.transpose();
      for (int i = 0; i < 3; ++i) {
        const Vec3 grad = n.cross(x[(i + 2) % 3] - x[(i + 1) % 3]) / a2;  // gradient of the hat function
        for (int d = 0; d < 3; ++d) g.emplace_back(3 * t + d, faces_(t, i), grad[d]);
      }
    }
    G_.resize(3 * nt, nv);
    G_.setFromTriplets(g.begin(), g.end());
    Eigen::VectorXd w(3 * nt);
    for (int t = 0; t < nt; ++t) w.segment<3>(3 * t).setConstant(area_[t]);
    GtA_ = G_.transpose() * w.asDiagonal();
    // Scale eps with the mean triangle area, so `anchor` is dimensionless like the Laplacian.
    const double mean_area = area_.sum() / std::max(nt, 1);
    eps2_ = eps_ * eps_ * mean_area;
    SpMat I(nv, nv);
    I.setIdentity();
    SpMat A = SpMat(GtA_ * G_) + eps2_ * I;
    solver_.compute(A);
    if (solver_.info() != Eigen::Success) throw std::runtime_error("deformation_transfer: factorisation failed");
  }

  Points apply(const Mesh& F, const Points& R0, const Points& R1) override {
    const int nt = static_cast<int>(faces_.rows());
    Eigen::MatrixXd g(3 * nt, 3);  // row 3t+d, column c: d-th component of coordinate c's gradient
    for (int t = 0; t < nt; ++t) {
      auto corner = [&](const Points& X, int i) { return Vec3(X.row(faces_(t, i)).transpose()); };
      const Eigen::Matrix3d V0 = frame(corner(R0, 0), corner(R0, 1), corner(R0, 2));
      const Eigen::Matrix3d V1 = frame(corner(R1, 0), corner(R1, 1), corner(R1, 2));
      Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
      Eigen::FullPivLU<Eigen::Matrix3d> lu(V0);
      if (lu.isInvertible()) S = V1 * lu.inverse();
      // The gradient of coordinate c of the map is row c of S P_t: column c of P_t S^T.
      g.block<3, 3>(3 * t, 0) = proj_[t] * S.transpose();
    }
    const Points anchor = F.positions() + (R1 - R0);
    const Eigen::MatrixXd rhs = GtA_ * g + eps2_ * Eigen::MatrixXd(anchor);
    return Points(solver_.solve(rhs));
  }

 private:
  double eps_, eps2_ = 0;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces_;
  SpMat G_, GtA_;
  Eigen::VectorXd area_;
  std::vector<Eigen::Matrix3d> proj_;
  Eigen::CholmodSupernodalLLT<SpMat> solver_;
};

}  // namespace

StrategyInfo<Transfer> deformation_transfer_info() {
  return {"deformation_transfer",
          "Sumner & Popovic 2004: R0 -> R1 deformation gradients applied to F's triangles, one Poisson solve",
          {{"anchor", ParamType::Double, "0.001",
            "weight pulling each vertex toward F + (R1 - R0) (dimensionless; fixes translation)"}},
          [](const Params& p) { return std::make_unique<DeformationTransfer>(p); }};
}

}  // namespace mimic
