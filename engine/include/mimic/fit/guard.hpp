#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header: the guard and untangle on their own. Positions: #V by 3, F's topology.
#include <utility>
#include <vector>

#include "mimic/geometry/crossings.hpp"
#include "mimic/geometry/mesh.hpp"

namespace mimic {

// The guard on its own: moves from `from` toward `to` (#V by 3 each, F's topology) as far as
// the surface stays clean, as SchedulerOptions::guard describes, with F as the rest shape and
// F's own crossings (OwnCrossings) allowed; flips count only with `check_flips`. `from` must
// be clean in that sense (F itself is). `own` and `tree` as untangle's below.
Points guard_toward(const Mesh& F, const Points& from, const Points& to, int rings, bool check_flips,
                    int* held_back = nullptr, const OwnCrossings* own = nullptr, TriangleTree* tree = nullptr);

// Where `to` (#V by 3, F's topology) passes through itself and F does not, moves the two
// parts together instead: the corners of each crossing pair go halfway to the pair's mean offset
// from F, round after round, until nothing new crosses or `max_rounds` have passed. Made for
// surfaces in contact in F (lips closed at the mouth corners, lids, a fold) that an expression
// presses together, where the smallest change that keeps them apart is to share their motion;
// holding them back at F instead costs the whole motion of the region (on the shared smile,
// 2.91 against 2.10 mm on the moving vertices). Where F crosses itself, its triangles lie a
// hair apart: after 30 rounds a patch around such a contact that still crosses takes F's own
// shape there, moved as one by its mean offset. The result may still cross after `max_rounds`
// (`crossing_left` counts the pairs): then follow with guard_toward. `moved` counts the vertices
// changed.
// `own`: F's own crossings (OwnCrossings of F) where the caller has them already, as a video's
// frames do; found here otherwise. With `float32`, every row it
// moves is rounded to float32, as a file of floats stores it, so that what it checks is what
// is stored (rounding can close a gap of nanometres); `to` should be so rounded already.
// `tree`: a broad phase on F's triangles the caller keeps (refitted here, so any shape of F's
// it was last fitted to will do), as a video's frames do; built here otherwise.
Points untangle(const Mesh& F, const Points& to, int max_rounds = 100, int* moved = nullptr,
                int* crossing_left = nullptr, const OwnCrossings* own = nullptr,
                bool float32 = false, TriangleTree* tree = nullptr);

}  // namespace mimic
