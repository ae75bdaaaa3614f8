// Alignment from base points: Umeyama, robust to gross outliers; ICP refinement.
#include <doctest/doctest.h>

#include <random>

#include "mimic/fit/align.hpp"
#include "mimic/core/error.hpp"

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

TEST_CASE("align: point-to-plane ICP finds the rigid motion between two views of a surface that changed in part") {
  // One wavy surface seen twice: the second time a third of it has bulged (an expression) and
  // the whole is turned and shifted. Trimmed ICP must follow the unchanged part.
  Target fixed;
  fixed.points.resize(60 * 60, 3);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      fixed.points.row(60 * i + j) << 0.002 * i, 0.002 * j, 0.01 * std::sin(0.15 * i) * std::cos(0.1 * j);
  fixed.estimate_normals(12, Vec3(0.06, 0.06, 1.0));
  fixed.build_index();
  Points view = fixed.points;
  for (int k = 0; k < view.rows(); ++k)
    if (view(k, 0) > 0.08) view(k, 2) += 0.004 * std::sin(30.0 * (view(k, 0) - 0.08));  // the bulge
  Similarity off;
  off.rotation = Eigen::AngleAxisd(0.04, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  off.translation = Vec3(0.002, -0.003, 0.002);
  Points moving = view;
  for (int k = 0; k < moving.rows(); ++k) moving.row(k) = off.apply(view.row(k).transpose()).transpose();
  const Similarity fix = icp_point_to_plane(moving, fixed, 50);
  double err = 0;  // over every point, bulged or not: the motion, not the fit
  for (int k = 0; k < moving.rows(); ++k)
    err = std::max(err, (fix.apply(moving.row(k).transpose()) - Vec3(view.row(k).transpose())).norm());
  MESSAGE("worst point after ICP: " << err << " (offset moved points up to " << (moving - view).rowwise().norm().maxCoeff() << ")");
  CHECK(err < 1e-4);
  // Untrimmed, the bulge drags the fit off.
  const Similarity all = icp_point_to_plane(moving, fixed, 50, 1.0);
  double err_all = 0;
  for (int k = 0; k < moving.rows(); ++k)
    err_all = std::max(err_all, (all.apply(moving.row(k).transpose()) - Vec3(view.row(k).transpose())).norm());
  MESSAGE("untrimmed: " << err_all);
  CHECK(err_all > 10 * std::max(err, 1e-5));
  CHECK(icp_point_to_plane(moving, fixed, 0).translation.norm() == 0.0);  // no rounds, no motion
}
