#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// Bringing T into F's frame from the base points.
#include <string>

#include "mimic/geometry/target.hpp"
#include "mimic/core/types.hpp"

namespace mimic {

// x_F = scale * rotation * x_T + translation
struct Similarity {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 translation = Vec3::Zero();
  Vec3 apply(const Vec3& x) const { return scale * rotation * x + translation; }
  Similarity inverse() const {
    Similarity inv;
    inv.scale = 1.0 / scale;
    inv.rotation = rotation.transpose();
    inv.translation = -(inv.scale * inv.rotation * translation);
    return inv;
  }
};

// Umeyama's least-squares similarity (or rigid, with_scale = false) taking src rows onto dst
// rows (#N by 3 each, N >= 3). `weights` (#N, optional) weigh the pairs.
Similarity umeyama(const Points& src, const Points& dst, bool with_scale,
                   const Eigen::VectorXd* weights = nullptr);

struct AlignmentReport {
  std::string method;  // none | rigid | similarity
  Similarity transform;
  int pairs = 0, inliers = 0;
  // The base points' residual, world units: before, and under `transform` (over the inliers of
  // the base-point fit; once ICP has refined the transform, over every pair it was fitted to).
  double rms_before = 0.0, rms_after = 0.0;
};

// The RMS distance from S(src_i) to dst_i over every row, world units. For a residual under a
// transform that a later step changed (ICP after the base points), so the report stays true.
double residual_rms(const Similarity& S, const Points& src, const Points& dst);

// Robust to a few wrong pairs: RANSAC over minimal triples (fixed seed) followed by a trimmed
// refit on the inliers (residual under `inlier_ratio` times the median residual of the best
// hypothesis, at least 3 pairs).
// With robust = false: plain least squares over all pairs (for points chosen to be rigid).
AlignmentReport align_base_points(const Points& target, const Points& reference,
                                  const std::string& method, double inlier_ratio = 3.0, bool robust = true);

// Rigid ICP refinement of `moving` onto the vertices `fixed` (both #N by 3, one frame):
// point-to-point, nearest vertex, keeping the `keep` fraction of closest pairs each round
// (trimmed ICP, Chetverikov et al. 2002), since T sees more than F holds (neck, shoulders).
// Returns the increment to compose after the current transform.
Similarity icp_refine(const Points& moving, const Points& fixed, int iterations, double keep = 0.7);

// Rigid trimmed point-to-plane ICP of `moving` (#N by 3) onto `fixed` (its points, unit normals
// and index, in the same frame). Each round pairs every moving point with its nearest fixed
// point (pairs on a border of `fixed` are dropped: a hole's edge is not the surface), keeps the
// `keep` fraction with the smallest residuals along the fixed normal, and takes the linearised
// rigid step that minimises them (Chen & Medioni 1992). Meant for two views of one surface that
// differ in part (one person, two expressions): where the surface moved the residuals are large
// and fall out, so the fit follows the rigid rest. Stops early once a step moves no point by
// more than `tol` world units. Returns the increment to compose after the current transform.
Similarity icp_point_to_plane(const Points& moving, const Target& fixed, int iterations, double keep = 0.5,
                              double tol = 1e-7);

// a then b: x -> b(a(x)).
Similarity compose(const Similarity& a, const Similarity& b);

}  // namespace mimic
