#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header (engine-private): a job's base points found by a detector (detect.cpp).
#include <nlohmann/json.hpp>
#include <string>

#include "mimic/fit/job.hpp"

namespace mimic::fit_detail {

// kStableBasePoints in mimic's order, in which a detector's points come: the eye corners, the nose.
inline constexpr int kStableRows[] = {0, 3, 6, 9, 12, 13, 14, 15, 16, 17, 18, 19};

// The target's base points found by `detector` in opt.image, or in a shading of `depth`, as
// pixels (#L by 2) in `pixels`, L being the reference side's count. No face found: an
// InputError naming the image, unless detection->missing_ok (then the pixels are NaN).
void detect_base_points(const JobOptions& opt, const DepthImage& depth, const Camera& cam, const BasePoints& base,
                        Detector* detector, Eigen::MatrixX2d& pixels, BaseDetection* detection);
// F's base points found on F by `detector` (find_mesh_landmarks) into `base`'s reference side,
// and their file's text (reference_base_text). No face found: an InputError naming opt.reference.
std::string detect_reference_base(const JobOptions& opt, const Mesh& F, Detector* detector, BasePoints& base);
// "u v" a line, in the base points' order, NaN where none was found: a file a user can correct
// and give back as a depth target's --base-target (read_target_base reads pixel rows).
std::string detected_base_file(const Inputs& in);
// Where and what the detector found: each point as a pixel and in F's frame (absent where missing).
nlohmann::json detection_json(const Inputs& in);

}  // namespace mimic::fit_detail
