// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This file: a job's options resolved, once.
#include "mimic/fit/plan.hpp"

#include <cmath>
#include <string>

#include "mimic/core/error.hpp"

namespace mimic {

PipelineSpec PipelineSpec::parse(const std::string& text) {
  std::vector<std::string> parts;
  size_t pos = 0;
  while (true) {
    const auto plus = text.find('+', pos);
    parts.push_back(text.substr(pos, plus == std::string::npos ? std::string::npos : plus - pos));
    if (plus == std::string::npos) break;
    pos = plus + 1;
  }
  if (parts.size() < 2)
    throw InputError("pipeline '" + text + "' needs at least a correspondence and a deformation: corr+[filter+...]+deform");
  PipelineSpec p;
  p.correspondence = StrategySpec::parse(parts.front());
  p.deformation = StrategySpec::parse(parts.back());
  p.filters.clear();
  for (size_t i = 1; i + 1 < parts.size(); ++i) p.filters.push_back(StrategySpec::parse(parts[i]));
  return p;
}

std::string PipelineSpec::str() const {
  std::string s = correspondence.str();
  for (const auto& f : filters) s += "+" + f.str();
  return s + "+" + deformation.str();
}

Pipeline make_pipeline(const Registry& registry, const PipelineSpec& spec) {
  Pipeline p;
  p.correspondence = registry.correspondence.create(spec.correspondence);
  for (const auto& f : spec.filters) {
    p.filters.push_back(registry.filter.create(f));
    p.filter_names.push_back(f.name);
  }
  p.deformation = registry.deformation.create(spec.deformation);
  return p;
}

void check_edge_unit(const std::string& unit) {
  if (unit != "face" && unit != "mesh") throw InputError("unknown edge unit '" + unit + "' (valid: face, mesh)");
}

FitLengths fit_lengths(const SchedulerOptions& o, const Mesh& surface, const BasePoints& base) {
  check_edge_unit(o.edge_unit);
  FitLengths l;
  if (o.edge_unit == "mesh") {
    l.unit_edge = surface.mean_edge_length();
  } else {
    // The ICT face model's mesh of 9.4k vertices: its 32 base points spread 13.0 of its mean edges.
    constexpr double kEdgesPerSpread = 13.0;
    l.unit_edge = base.ref_spread() / kEdgesPerSpread;
    if (!(l.unit_edge > 0)) throw InputError("--edge-unit face: the base points on F do not spread (give --edge-unit mesh)");
  }
  l.radius = o.radius > 0 ? o.radius : o.radius_edges * l.unit_edge;
  l.edge_ratio = surface.mean_edge_length() / l.unit_edge;
  if (!(l.radius > 0)) throw InputError("the search radius must be positive (got " + std::to_string(l.radius) + ")");
  if (!(l.edge_ratio > 0) || !std::isfinite(l.edge_ratio))
    throw InputError("F's mean edge is " + std::to_string(surface.mean_edge_length()) + ": the mesh has no extent");
  return l;
}

}  // namespace mimic
