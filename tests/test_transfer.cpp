// Transfer strategies: R0 -> R1 put onto F.
#include <doctest/doctest.h>

#include <random>

#include "builtin.hpp"
#include "helpers.hpp"

using namespace mimic;

namespace {

using test::registry;

// A: the curved 12 x 12 grid. B = A + a smooth identity offset (a broad bump); the expression
// is a local smooth displacement, the same on both (as the ICT model's expressions are).
struct Synthetic {
  Mesh F = test::small_case().F;
  Points A, B, expr;
  Synthetic() {
    A = F.positions();
    B = A;
    expr = Points::Zero(A.rows(), 3);
    for (int v = 0; v < A.rows(); ++v) {
      const double x = A(v, 0), y = A(v, 1);
      B(v, 2) += 0.3 * std::exp(-((x - 3) * (x - 3) + (y - 8) * (y - 8)) / 20.0);
      B(v, 0) += 0.05 * y;
      const double r2 = (x - 6) * (x - 6) + (y - 5) * (y - 5);
      expr.row(v) = Vec3(0.1, -0.2, 0.4).transpose() * std::exp(-r2 / 6.0);
    }
  }
};

}  // namespace

TEST_CASE("transfer: displacement recovers A + expression from B and B + expression") {
  Synthetic s;
  for (const char* spec : {"displacement:smooth=0", "displacement:frames=true,smooth=0"}) {
    CAPTURE(spec);
    auto t = registry().transfer.create(StrategySpec::parse(spec));
    t->precompute(s.F);
    const Points R = t->apply(s.F, s.B, s.B + s.expr);
    const double err = (R - (s.A + s.expr)).rowwise().norm().maxCoeff();
    const double moved = s.expr.rowwise().norm().maxCoeff();
    CHECK(err < 0.1 * moved);  // frames rotate by the local tilt of B against A: small here
    if (std::string(spec) == "displacement:smooth=0") CHECK(err < 1e-12);
  }
}

TEST_CASE("transfer: displacement's low-pass removes per-vertex noise of the fits and keeps a broad expression") {
  // A 61 x 61 grid; the expression is a bump 15 edges wide, the fits' noise is +-0.2 per vertex.
  const Mesh F = test::grid(61, 61);
  const Points P = F.positions();
  Points expr = Points::Zero(P.rows(), 3), noise(P.rows(), 3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int v = 0; v < P.rows(); ++v) {
    const double r2 = (P(v, 0) - 30) * (P(v, 0) - 30) + (P(v, 1) - 30) * (P(v, 1) - 30);
    expr(v, 2) = std::exp(-r2 / (2 * 15.0 * 15.0));
    noise.row(v) << u(rng), u(rng), u(rng);
  }
  double err[2];
  for (int smooth : {0, 1}) {
    auto t = registry().transfer.create(StrategySpec::parse(smooth ? "displacement" : "displacement:smooth=0"));
    t->precompute(F);
    err[smooth] = (t->apply(F, P, P + expr + noise) - (P + expr)).rowwise().norm().mean();
  }
  MESSAGE("mean error, raw / low-passed: " << err[0] << " / " << err[1]);
  CHECK(err[1] < 0.5 * err[0]);
  auto t = registry().transfer.create(StrategySpec::parse("displacement"));
  t->precompute(F);
  Points shift = P;
  shift.col(0).array() += 0.7;  // a uniform offset passes through unchanged
  CHECK((t->apply(F, P, shift) - shift).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("transfer: R0 == R1 returns F for every transfer strategy") {
  Synthetic s;
  for (const auto& info : registry().transfer.all()) {
    CAPTURE(info.name);
    auto t = registry().transfer.create({info.name, {}});
    t->precompute(s.F);
    const Points R = t->apply(s.F, s.B, s.B);
    CHECK((R - s.A).cwiseAbs().maxCoeff() < 1e-7);  // a sparse solve away from exact
  }
}

TEST_CASE("transfer: local frames carry an offset through a rotated region") {
  // R0 is F turned by 90 degrees about x: the offset measured on R0 along R0's normal (its +y)
  // must land along F's normal (+z), not along +y.
  const Mesh F = test::grid(6, 6);
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  Points R0 = F.positions();
  for (int v = 0; v < R0.rows(); ++v) R0.row(v) = (rot * R0.row(v).transpose()).transpose();
  Mesh shape0 = F;
  shape0.set_positions(R0);
  Points R1 = R0;
  for (int v = 0; v < R0.rows(); ++v) R1.row(v) += 0.5 * shape0.normal(v).transpose();
  auto framed = registry().transfer.create(StrategySpec::parse("displacement:frames=true"));
  framed->precompute(F);
  const Points R = framed->apply(F, R0, R1);
  for (int v = 0; v < R.rows(); ++v) {
    const Vec3 d = (R.row(v) - F.positions().row(v)).transpose();
    CHECK(d.z() == doctest::Approx(0.5));
    CHECK(std::abs(d.y()) < 1e-9);
  }
  auto raw = registry().transfer.create(StrategySpec::parse("displacement:frames=false"));
  raw->precompute(F);
  CHECK(std::abs((raw->apply(F, R0, R1) - F.positions()).col(2).maxCoeff()) < 1e-9);  // went along y instead
}

TEST_CASE("transfer: deformation transfer follows a smooth expression on a different face") {
  Synthetic s;
  auto t = registry().transfer.create(StrategySpec::parse("deformation_transfer"));
  t->precompute(s.F);
  const Points R = t->apply(s.F, s.B, s.B + s.expr);
  const Points truth = s.A + s.expr;
  const double err = (R - truth).rowwise().norm().mean(), moved = s.expr.rowwise().norm().mean();
  MESSAGE("deformation transfer: mean error " << err << " against a mean expression of " << moved);
  CHECK(err < 0.2 * moved);
}
