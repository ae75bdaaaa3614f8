#pragma once
// Named settings: a pipeline and the schedule options that go with it, asked for by name
// (`--pipeline NAME` in transfer, bench and sequence). `mimic list` prints this table, so what a
// name expands to cannot drift from what it runs.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mimic/fit/job.hpp"

namespace mimic {

struct Preset {
  std::string name;
  std::string summary;   // one line
  std::string pipeline;  // corr+filter+...+deform
  // The schedule options the preset sets; the others keep the command's defaults. Units and
  // meaning as in SchedulerOptions.
  std::optional<int> iterations;
  std::optional<double> radius_edges, relax;
  std::optional<std::string> step, pull, edge_unit;
  std::optional<int> guard_rings, base_rings;
  bool guard_once = false;  // --guard-once
  // --depth-smooth (DepthOptions::smooth, pixels) for a depth image; a cloud or a mesh has no
  // pixels to smooth, and keeps its points as read.
  std::optional<int> depth_smooth;
  std::optional<std::string> neutral_deform;  // --neutral-deform (JobOptions::neutral_deformation)
};

// The presets, in the order `mimic list` shows them.
const std::vector<Preset>& presets();
const Preset* find_preset(const std::string& name);  // nullptr when there is none of that name

// What the preset sets, as the options of `mimic transfer` spell it, in order:
// {"--pipeline", spec}, then {"--iterations", "6"}, {"--pull", "plane"}, ... for what it sets.
std::vector<std::pair<std::string, std::string>> preset_options(const Preset& preset);

// Which preset a command runs when it is given no pipeline. One name each, so that choosing
// another default is a one-line change here.
inline constexpr const char* kDefaultPreset = "default";  // one fit
inline constexpr const char* kTwoFitsDefaultPreset = "two-fits";  // with --target-neutral
inline constexpr const char* kSequencePreset = "video";  // every fit of `mimic sequence`

// A --pipeline value, a preset's name or a spec corr+filter+...+deform, into `job`: its
// pipeline, and what the preset sets of its schedule, depth smoothing and neutral deformation,
// except the options `given` says the user gave on the command line (by the option names
// preset_options uses): an option the user gives wins over the preset. A word without '+' that
// names no preset is an InputError listing the presets.
void resolve_pipeline(const std::string& text, JobOptions& job,
                      const std::function<bool(const std::string& option)>& given);

}  // namespace mimic
