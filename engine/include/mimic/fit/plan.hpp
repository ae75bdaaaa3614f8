#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header: what a job's options resolve to, once, for its stages to take their part of:
// the strategies built from their specs (an unknown name or parameter fails here, before any
// file is read), and the lengths the options count in edges, in world units, for the surface a
// fit deforms.
#include <string>
#include <vector>

#include "mimic/fit/scheduler.hpp"
#include "mimic/strategy/registry.hpp"

namespace mimic {

// "corr+filter+...+deform", each part a strategy spec ("laplacian:weight=10").
struct PipelineSpec {
  StrategySpec correspondence{"ratio", {}};
  std::vector<StrategySpec> filters{StrategySpec{"crossing", {}}};
  StrategySpec deformation{"laplacian", {}};
  static PipelineSpec parse(const std::string& text);  // at least "corr+deform"
  std::string str() const;
};

// The strategies of `spec`, built; InputError naming an unknown strategy or parameter.
Pipeline make_pipeline(const Registry& registry, const PipelineSpec& spec);

// The lengths of one fit, world units. The edge unit (SchedulerOptions::edge_unit) is the
// fitted surface's mean edge ("mesh"), or 1/13 of the spread of the base points on F ("face"),
// so that a denser mesh of one face searches as far and pulls patches as wide.
struct FitLengths {
  double unit_edge = 0;   // what D, the weights and the base rings are counted in
  double radius = 0;      // D: SchedulerOptions::radius, or radius_edges unit edges
  double edge_ratio = 0;  // the surface's mean edge / unit_edge (FitContext::edge_ratio)
};
// For a fit of `surface` (F, or the rest shape it starts from) with `base`'s reference side on
// it. InputError on an unknown unit, base points that do not spread (unit "face"), a radius that
// is not positive, or a surface without extent.
FitLengths fit_lengths(const SchedulerOptions& o, const Mesh& surface, const BasePoints& base);
// InputError unless `unit` is an edge unit ("face" or "mesh").
void check_edge_unit(const std::string& unit);

}  // namespace mimic
