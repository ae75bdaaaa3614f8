#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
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

// The default pipeline of every fit of a video: two fits' settings (docs/two-fits.md), with
// laplacian unmatched=rest: each frame's base points move R0 first (the warm start), and the
// unpaired vertices are then held where that put them. Of the last frame's fit only the shape
// of the base points' patches carries over, so nothing drifts over a video, and one
// factorisation serves every iteration of every frame.
inline constexpr const char* kSequencePipeline =
    "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03,unmatched=rest";

// The default transfer of a video: `displacement` low-passed over 10 mean edges rather than a
// still's 6, since depth and base-point noise are fresh in every frame. On the shared video it
// measured the same error with noisy base points and 2.26 -> 2.07 mm with detector ones, and
// less jitter with both (docs/video.md). The low-pass also blurs the expression
// itself (the shared video's truth through it: 0.45 mm off at 6 edges, 0.81 at 10). The depth
// flow's slide does not go through it (SequenceOptions::flow_spacing).
inline constexpr const char* kSequenceTransfer = "displacement:smooth=10";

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
