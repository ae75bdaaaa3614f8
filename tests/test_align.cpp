// Alignment from base points: Umeyama, robust to gross outliers; ICP refinement.
#include <doctest/doctest.h>

#include <random>

#include "mimic/align.hpp"
#include "mimic/error.hpp"

using namespace mimic;

namespace {
Similarity known() {
  Similarity S;
  S.scale = 1.3;
  S.rotation = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  S.translation = Vec3(0.1, -0.4, 2.0);
  return S;
}
}  // namespace

TEST_CASE("align: Umeyama recovers a known similarity, and rigid has unit scale") {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  Points src(20, 3), dst(20, 3);
  const Similarity S = known();
  for (int i = 0; i < 20; ++i) {
    src.row(i) << g(rng), g(rng), g(rng);
    dst.row(i) = S.apply(src.row(i).transpose()).transpose();
  }
  const Similarity E = umeyama(src, dst, true);
  CHECK(E.scale == doctest::Approx(1.3));
  CHECK((E.rotation - S.rotation).norm() < 1e-9);
  CHECK((E.translation - S.translation).norm() < 1e-9);
  CHECK(umeyama(src, dst, false).scale == 1.0);
  const Similarity I = compose(S, S.inverse());
  CHECK((I.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  CHECK(I.translation.norm() < 1e-12);
}

TEST_CASE("align: noise and two gross outliers among 32 base points do not pull the alignment") {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1), noise(0, 0.002);
  Points src(32, 3), dst(32, 3);
  const Similarity S = known();
  for (int i = 0; i < 32; ++i) {
    src.row(i) << 0.05 * g(rng), 0.05 * g(rng), 0.05 * g(rng);
    dst.row(i) = (S.apply(src.row(i).transpose()) + Vec3(noise(rng), noise(rng), noise(rng))).transpose();
  }
  dst.row(3) += Vec3(0.3, 0, 0).transpose();  // two wrong base points
  dst.row(17) += Vec3(0, -0.25, 0.1).transpose();
  const AlignmentReport rep = align_base_points(src, dst, "similarity");
  CHECK(rep.inliers <= 30);
  CHECK(rep.inliers >= 26);
  CHECK(rep.transform.scale == doctest::Approx(1.3).epsilon(0.02));
  CHECK((rep.transform.rotation - S.rotation).norm() < 0.05);
  CHECK(rep.rms_after < 0.006);
  // Plain least squares is pulled off by the same two points.
  const Similarity naive = umeyama(src, dst, true);
  CHECK((naive.translation - S.translation).norm() > 2 * (rep.transform.translation - S.translation).norm());
  CHECK_THROWS_AS(align_base_points(src, dst, "affine"), InputError);
}

TEST_CASE("align: ICP refinement closes a small rigid offset between a cloud and the surface it samples") {
  Points fixed(400, 3);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) fixed.row(20 * i + j) << 0.01 * i, 0.01 * j, 0.02 * std::sin(0.3 * i) * std::cos(0.2 * j);
  Similarity off;
  off.rotation = Eigen::AngleAxisd(0.03, Vec3::UnitZ()).toRotationMatrix();
  off.translation = Vec3(0.003, -0.002, 0.001);
  Points moving = fixed;
  for (int i = 0; i < moving.rows(); ++i) moving.row(i) = off.apply(fixed.row(i).transpose()).transpose();
  const Similarity fix = icp_refine(moving, fixed, 30, 1.0);
  double err = 0;
  for (int i = 0; i < moving.rows(); ++i) err = std::max(err, (fix.apply(moving.row(i).transpose()) - Vec3(fixed.row(i).transpose())).norm());
  CHECK(err < 1e-4);
}
