#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// JSON pieces the engine's reports share (engine-private: nlohmann stays out of the public headers).
#include <nlohmann/json.hpp>

#include "mimic/fit/align.hpp"

namespace mimic {

// method, scale, rotation (3 rows), translation, pairs, inliers, rms_before, rms_after.
nlohmann::json alignment_json(const AlignmentReport& a);

}  // namespace mimic
