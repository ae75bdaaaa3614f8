#pragma once
// Depth videos: B performs in front of a depth camera, and A's mesh performs the same, frame
// by frame. What does not change is computed once (F's factorisations, the neutral fit R0, the
// neutral view's kd-tree); each frame's fit starts from the previous frame's, its head pose
// from its own base points, and the pose, base points and result are filtered over time.
#include <memory>
#include <string>
#include <vector>

#include "mimic/job.hpp"

namespace mimic {

// The files of a video's frames, in order. `spec` is one of
//   - a printf pattern ("depth/frame_%04d.png"): every number from the lowest to the highest
//     that the folder holds; a gap is an InputError naming the first missing file;
//   - a folder: its files ending in `ext` (".png", ".txt"), sorted by name;
//   - a list file (.txt, .lst): one path per line, relative to the list's folder; '#' comments.
// Never empty: no frame at all is an InputError naming `spec`.
std::vector<std::string> list_frames(const std::string& spec, const std::string& ext);

// Adaptive low-pass for a stream of 3D points (the One Euro filter, Casiez et al. 2012): the
// cut-off frequency rises with the speed, so slow drift and per-frame noise are smoothed while
// fast motion passes with little lag.
struct OneEuro {
  double min_cutoff = 1.5;  // Hz, the cut-off at rest
  double beta = 0.0;        // Hz added per world unit per second of (filtered) speed
  double d_cutoff = 1.0;    // Hz, for the speed estimate
  bool started = false;
  Vec3 x = Vec3::Zero(), dx = Vec3::Zero();
  // The filtered value of `raw`, `dt` seconds after the last one.
  Vec3 operator()(const Vec3& raw, double dt);
};

// The default pipeline of every fit of a video: two fits' settings (README, "Two fits"), with
// the unpaired vertices held toward R0 (laplacian unmatched=rest) so that one factorisation
// serves every iteration of every frame and nothing drifts from frame to frame.
inline constexpr const char* kSequencePipeline =
    "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03,unmatched=rest";

// The default transfer of a video: `displacement` low-passed over 10 mean edges rather than a
// still's 6, since depth and base-point noise are fresh in every frame. On the shared video it
// measured the same error with noisy base points and 2.26 -> 2.07 mm with detector ones, and
// less jitter with both (README, "A performance").
inline constexpr const char* kSequenceTransfer = "displacement:smooth=10";

struct SequenceOptions {
  // F, its base points, the camera, depth options, the pipeline and schedule of the neutral
  // fit, the transfer strategy. `job.target_neutral` (with `job.base_target_neutral`) names a
  // separate neutral image; without it the neutral is frame `neutral_frame`.
  JobOptions job;
  SequenceOptions() {
    job.pipeline = PipelineSpec::parse(kSequencePipeline);
    job.transfer = StrategySpec::parse(kSequenceTransfer);
    job.schedule.pull = "plane";  // the depth corrects the shape without sliding it (README, "Two fits")
  }
  std::vector<std::string> frames, base_frames;  // a depth image and its base points per frame
  int neutral_frame = 0;
  double fps = 30.0;
  // Per frame: fit iterations starting from the previous frame's fit (the neutral fit uses
  // job.schedule.iterations), and point-to-plane ICP rounds onto the neutral view starting
  // from the previous frame's head pose.
  int iterations = 2;
  int icp = 8;
  // Temporal filters (OneEuro: min_cutoff Hz, beta Hz per mean edge of F per second of speed)
  // on the head pose, on the base points in F's frame (a missing one holds its filtered place)
  // and on each vertex's offset from F in the result.
  double min_cutoff = 1.0, beta = 1.0;
};

struct FrameReport {
  int index = 0;
  std::string depth, base_points;
  AlignmentReport alignment;  // camera -> F, through the neutral view
  std::vector<int> base_used, base_missing;
  int target_points = 0, pairs_found = 0, pairs_kept = 0;
  int untangled = 0, held_back = 0;  // vertices untangle moved, and the guard then held back
  double ms_load = 0, ms_align = 0, ms_fit = 0, ms_transfer = 0, ms_write = 0;
};

class SequenceTracker {
 public:
  // Loads F and the neutral view, and fits R0; InputError on bad input. Frames are read by track().
  SequenceTracker(const Registry& registry, SequenceOptions options);
  ~SequenceTracker();

  const Mesh& reference() const;  // F
  const Inputs& neutral() const;  // the neutral view, in F's frame
  const Points& neutral_fit() const;  // R0
  double ms_neutral() const;      // loading and fitting the neutral view
  int frames() const { return static_cast<int>(opt_.frames.size()); }

  // A with frame `i`'s expression (#V by 3, F's frame). Frames must come in order, each once.
  Points track(int i, FrameReport& report);

 private:
  struct State;
  SequenceOptions opt_;
  std::unique_ptr<State> s_;
};

// sequence.json: the inputs, the neutral fit, each frame's report, and the totals (ms per
// phase, frames per second over `ms_total`, the whole run's wall time).
std::string sequence_json(const SequenceOptions& opt, const SequenceTracker& tracker,
                          const std::vector<FrameReport>& frames, double ms_total);

}  // namespace mimic
