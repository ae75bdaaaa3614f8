#pragma once
// What `mimic eval` and `mimic bench` report for one result R against a ground truth G.
#include <limits>

#include "mimic/metrics.hpp"
#include "mimic/target.hpp"

namespace mimic {

struct Evaluation {
  ErrorStats all;     // |R - G| over every vertex
  ErrorStats rigid;   // the same after the best rigid alignment of R onto G
  ErrorStats moving;  // over the vertices where |G - F| > moving_threshold (needs F)
  int moving_count = 0;
  double fit_rms = std::numeric_limits<double>::quiet_NaN();  // target points -> R (needs T)
  int flipped = 0;             // triangles of R flipped against F (against G without F)
  int self_intersections = 0;  // intersecting pairs of non-adjacent triangles in R
  int self_intersections_reference = 0;  // the same in F (or G)
  int self_intersections_introduced = 0;  // pairs that intersect in R but not in F (or G)
};

// R, G, F: #V by 3 positions of `topology`'s mesh, world units. F and T may be null.
Evaluation evaluate(const Mesh& topology, const Points& R, const Points& G, const Points* F, const Target* T,
                    double moving_threshold);

}  // namespace mimic
