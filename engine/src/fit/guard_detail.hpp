#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header (engine-private): the guard's and untangle's steps, as the scheduler runs them
// on a broad phase it keeps.
#include <utility>
#include <vector>

#include "mimic/fit/scheduler.hpp"
#include "mimic/geometry/crossings.hpp"

namespace mimic::fit_detail {


// Moves from `prev` toward `next` as far as the surface stays clean: no intersecting pair of
// triangles that are not F's own (`own`) and no triangle flipped against the rest shape `rest`
// that `prev` had not flipped already (when `check_flips`). Returns the shape and counts the
// vertices held back.
Points guarded_step(const Mesh& mesh, const Triangles& faces, TriangleTree& tree, const Points& rest, const Points& prev,
                    const Points& next, const OwnCrossings& own, int rings,
                    bool check_flips, IterationReport& rep);


// untangle, with `tree` a broad phase on F's triangles (refitted here), `own` F's own
// crossings, and `rings` rings around each crossing pair's corners moved with them.
Points untangle_with(const Mesh& F, const Triangles& faces, TriangleTree& tree, const Points& to, int max_rounds,
                     int* moved, int* crossing_left, const OwnCrossings& own, bool float32,
                     int rings);

}  // namespace mimic::fit_detail
