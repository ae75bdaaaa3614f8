#pragma once
// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// Depth videos: B performs in front of a depth camera, and A's mesh performs the same, frame
// by frame. What does not change is computed once (F's factorisations, the neutral fit R0, the
// neutral view's kd-tree); each frame's head pose starts from its own base points, its fit
// from the previous frame's, the depth flow adds the skin's slide, and the result is
// low-passed over time with a few frames of look-ahead.
#include <memory>
#include <string>
#include <vector>

#include "mimic/depth/depth.hpp"
#include "mimic/depth/depth_flow.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/fit/presets.hpp"
#include "mimic/video/frames.hpp"

namespace mimic {

// The taps of a zero-phase low-pass over a video's frames: a Hamming-windowed sinc with its
// cut-off at `cutoff_hz`, 2m + 1 of them, m = ceil(0.8 fps / cutoff_hz) (6 at 30 fps and 4 Hz),
// summing to 1. Frame i's filtered value is Σ_k taps[m + k] x(i + k), k = -m..m: centred, so a
// motion below the cut-off comes through on time instead of late, as through a causal filter;
// the price is m frames of look-ahead.
std::vector<double> low_pass_taps(double cutoff_hz, double fps);

// A video's default pipeline and transfer, kSequencePipeline and kSequenceTransfer: presets.hpp,
// beside the preset `video` that names them.

struct SequenceOptions {
  // F, its base points, the camera, depth options, the pipeline and schedule of the neutral
  // fit, the transfer strategy. `job.target_neutral` (with `job.base_target_neutral`) names a
  // separate neutral image; without it the neutral is frame `neutral_frame`.
  JobOptions job;
  SequenceOptions() {
    job.pipeline = PipelineSpec::parse(kSequencePipeline);
    job.transfer = StrategySpec::parse(kSequenceTransfer);
    job.schedule.pull = "plane";  // the depth corrects the shape without sliding it (docs/two-fits.md)
    // Every frame and the neutral view denoised by a plane over 7 x 7 pixels (DepthOptions::
    // smooth): a depth camera's noise, fresh in every frame, otherwise makes the pixel grid's
    // normals point almost anywhere.
    job.depth.smooth = 3;
    // A frame's flow as it was measured before a still's took 30 rounds over 12,000 points:
    // with those, the shared video ran at 7 frames/s instead of 11-14, for 1.17 / 1.18 / 1.41 mm
    // (clean, noisy, detector base points) against 1.16 / 1.19 / 1.45.
    job.flow_prior = 0.005, job.flow_rounds = 6, job.flow_samples = 6000;
  }
  std::vector<std::string> frames, base_frames;  // a depth image and its base points per frame
  // base_frames empty: every frame's base points detected (job.detector), on `images` (an
  // intensity image per frame, registered to its depth) or, with none, on the depth's shading.
  // A frame whose detection fails goes on with its base points missing.
  std::vector<std::string> images;
  bool detects() const { return base_frames.empty(); }
  int neutral_frame = 0;
  double fps = 30.0;
  // Per frame: fit iterations starting from the previous frame's fit (the neutral fit uses
  // job.schedule.iterations), and point-to-plane ICP rounds onto the neutral view starting
  // from the previous frame's head pose.
  int iterations = 2;
  int icp = 8;
  // The cut-off of the zero-phase low-pass (low_pass_taps) on each vertex's offset from F in
  // the result, Hz. Depth and base-point noise are fresh in every frame, the performance's
  // motion is slower: speech moves the jaw at 2-4 Hz.
  double cutoff = 4.0;
  // How far either side of the neutral frame to look for frames at rest, seconds: their base
  // points are averaged with the neutral's (SequenceTracker::rest_frames). 0: the neutral
  // frame's alone. Not used with a separate neutral image.
  double rest_seconds = 1.0;
  // The flow's slide (job.flow_spacing, job.flow_prior, job.flow_rounds) is its own stream of
  // offsets (docs/video.md): low-passed over its node spacing, and over time at
  // `flow_cutoff` Hz, zero-phase like the fit's: each node sees a few hundred of the frame's
  // noisy points, and in a direction where its patch is nearly flat the depth noise comes
  // through amplified, fresh in every frame. On the denoised depth (job.depth.smooth) it needs
  // no lower cut-off than the fit's own 4 Hz (at 2 Hz, which the raw pixels needed, it trimmed
  // speech); the option is kept for depth that is noisier still.
  double flow_cutoff = 4.0;
};

struct FrameReport {
  int index = 0;
  std::string depth, base_points;
  AlignmentReport alignment;  // camera -> F, through the neutral view
  std::vector<int> base_used, base_missing;
  int target_points = 0, pairs_found = 0, pairs_kept = 0;
  int untangled = 0, held_back = 0;  // vertices untangle moved, and the guard then held back (summed over its passes)
  double ms_load = 0, ms_align = 0, ms_fit = 0, ms_transfer = 0, ms_write = 0;
  bool detected = false;  // base points detected, and a face found
  double ms_detect = 0;   // part of ms_load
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
  // ms_neutral's parts: F's base points (read, or found on F), the neutral view's (found, where
  // no file gives them), the rest of reading and aligning, the fit, the frames' precompute, and
  // the search for the frames that show B at rest (rest_frames).
  struct NeutralCost {
    double base_ref = 0, detect = 0, load = 0, fit = 0, precompute = 0, rest = 0;
  };
  const NeutralCost& ms_neutral_parts() const;
  int flow_nodes() const;         // DepthFlow's nodes; 0 with it off
  int frames() const { return static_cast<int>(opt_.frames.size()); }

  // A with frame `i`'s expression (#V by 3, F's frame). Frames must come in order, each once;
  // frame i is final once the low-pass's look-ahead has been fitted, so this reads and fits
  // frames up to i + m first (a report's ms are its own frame's, whenever they were spent).
  Points track(int i, FrameReport& report);
  int look_ahead() const;  // frames: the longer of the two low-passes' m
  // The frames next to the neutral one that show B at rest, whose base points were averaged
  // with the neutral's (ascending; empty with a separate neutral image).
  const std::vector<int>& rest_frames() const;

 private:
  // Frame i's fit and transfer: its offsets from F, before the low-pass and the guard; and
  // the flow's slide (empty with the flow off).
  struct Offsets;
  Offsets fit_frame(int i, FrameReport& report);
  struct Posed;
  // Read (its depth denoised), and aligned onto the neutral view.
  Posed pose_frame(int i, int icp_rounds, FrameReport& report);
  void rest_base_points();
  int rest_end() const;  // the last of the neutral and the rest frames
  Points rest_offset() const;  // #V by 3: the frames' mean offset from F while B rests, once they are fitted
  struct State;
  SequenceOptions opt_;
  std::unique_ptr<State> s_;
};

// sequence.json: the inputs, the neutral fit, each frame's report, and the totals (ms per
// phase, frames per second over `ms_total`, the whole run's wall time).
std::string sequence_json(const SequenceOptions& opt, const SequenceTracker& tracker,
                          const std::vector<FrameReport>& frames, double ms_total);

}  // namespace mimic
