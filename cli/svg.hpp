#pragma once
// A picture of one iteration, projected onto the xy plane (x right, y up): the reference F in
// light grey, R in blue, target points in red with their indices, kept pairs in green, base
// points (r_l as orange triangles on T, r'_l as purple rings on R).
#include <string>
#include <vector>

#include "mimic/scheduler.hpp"

namespace mimic {

std::string iteration_svg(const IterationReport& report, int K, const Mesh& F, const Mesh& R, const Target& T,
                          const BasePoints& base, const std::vector<Pair>& pairs, const std::vector<int>& status);

}  // namespace mimic
