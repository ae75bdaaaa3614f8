#pragma once
// A picture of one iteration, projected onto the xy plane (x right, y up): the reference F in
// light grey, R in blue, target points in red with their indices, kept pairs in green, base
// points (r_l as orange triangles on T, r'_l as purple rings on R).
#include <string>
#include <vector>

#include "mimic/eval/metrics.hpp"
#include "mimic/fit/scheduler.hpp"

namespace mimic {

std::string iteration_svg(const IterationReport& report, int K, const Mesh& F, const Mesh& R, const Target& T,
                          const BasePoints& base, const std::vector<Pair>& pairs, const std::vector<int>& status);

}  // namespace mimic

namespace mimic {

// Meshes of one topology side by side, seen from the front (+z toward the viewer, x right,
// y up, the faces' convention), each triangle shaded by its normal and coloured by the mean of
// its corners' `values` on a ramp from 0 to `vmax` (above: the top colour). `titles`, `values`
// (one per vertex) and `shapes` (#V by 3) have one entry per panel; `unit` labels the scale.
std::string error_panels_svg(const Triangles& faces, const std::vector<Points>& shapes,
                             const std::vector<Eigen::VectorXd>& values, const std::vector<std::string>& titles,
                             double vmax, const std::string& unit);

}  // namespace mimic

namespace mimic {

// An SVG document rendered to PNG bytes (librsvg onto a cairo surface, on white), at its own
// size times `scale`. std::runtime_error if librsvg cannot read it.
std::string svg_to_png(const std::string& svg, double scale = 1.0);

}  // namespace mimic
