#pragma once
// One transfer from files to files: load F, T and the base points, align T to F, run the
// scheduler, write R and its companions. The CLI's `transfer` and `bench` both run through here.
#include <string>
#include <vector>

#include "mimic/align.hpp"
#include "mimic/depth.hpp"
#include "mimic/io.hpp"
#include "mimic/registry.hpp"
#include "mimic/scheduler.hpp"

namespace mimic {

// "corr+filter+...+deform", each part a strategy spec ("laplacian:weight=10").
struct PipelineSpec {
  StrategySpec correspondence{"ratio", {}};
  std::vector<StrategySpec> filters{StrategySpec{"crossing", {}}};
  StrategySpec deformation{"laplacian", {}};
  static PipelineSpec parse(const std::string& text);  // at least "corr+deform"
  std::string str() const;
};

struct JobOptions {
  std::string reference;       // F: a mesh file
  std::string target;          // T: a cloud, a mesh, or a depth PNG (then `camera` is needed)
  std::string camera;          // camera.json, for depth PNG targets and pixel base points
  std::string base_reference;  // r'_l
  std::string base_target;     // r_l (3D in T's frame, or pixels "u v" with a depth target)
  DepthOptions depth;
  // none | rigid | similarity. Rigid by default: a depth camera measures true size, and a similarity
  // would scale B to A's size, fitting R to a face that does not exist.
  std::string align = "rigid";
  PipelineSpec pipeline;
  SchedulerOptions schedule;
};

// Loaded, validated and aligned inputs: T and the base points' r_l are in F's frame.
struct Inputs {
  Mesh F;
  Target T;
  BasePoints base;
  AlignmentReport alignment;
  std::vector<std::string> warnings;
  double ms_load = 0.0, ms_align = 0.0;
};

Inputs load_inputs(const JobOptions& opt);
Pipeline make_pipeline(const Registry& registry, const PipelineSpec& spec);

// Adds R (`out`, its extension picks the format) and, beside it, <stem>.correspondence.csv,
// <stem>.displacement.csv and <stem>.report.json to `batch`.
void add_outputs(OutputBatch& batch, const std::string& out, const JobOptions& opt, const Inputs& in,
                 const TransferResult& result, double ms_total);

// "0, 1, 8-24, 31": ascending ids with runs folded, as the slides list them.
std::string format_ranges(const std::vector<int>& ids);

}  // namespace mimic
