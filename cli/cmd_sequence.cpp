// `mimic sequence`: a depth video of B in, A performing the same out (A.glb, sequence.json).
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mimic/fit/landmarks.hpp"
#include "mimic/io/gltf.hpp"
#include "mimic/video/sequence.hpp"

namespace mimic::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;

// A progress bar with frames/s and ETA on a terminal; nothing otherwise (--verbose: a line a frame).
class FrameProgress {
 public:
  FrameProgress(const Globals& g, int frames) : g_(g), frames_(frames), tty_(isatty(2) && !g.quiet && !g.verbose) {}
  void frame(const FrameReport& r, int done, double ms_elapsed) {
    const double fps = 1000.0 * done / std::max(ms_elapsed, 1e-9);
    if (g_.verbose && !g_.quiet)
      std::fprintf(stderr, "frame %d/%d  %d points  base %zu used, %zu missing  pairs %d  kept %d  untangled %d  "
                   "held %d  (load %.0f, align %.0f, fit %.0f, transfer %.0f, write %.0f ms)\n",
                   r.index, frames_, r.target_points, r.base_used.size(), r.base_missing.size(),
                   r.pairs_found, r.pairs_kept, r.untangled, r.held_back,
                   r.ms_load, r.ms_align, r.ms_fit, r.ms_transfer, r.ms_write);
    if (!tty_) return;
    const int width = 30, fill = width * done / frames_;
    std::fprintf(stderr, "\r[%s%s] %d/%d frames  %.1f frames/s  ETA %.0f s ", std::string(fill, '#').c_str(),
                 std::string(width - fill, '.').c_str(), done, frames_, fps, (frames_ - done) / std::max(fps, 1e-9));
    if (done == frames_) std::fprintf(stderr, "\n");
  }

 private:
  const Globals& g_;
  int frames_;
  bool tty_;
};

}  // namespace

Command add_sequence(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("sequence", "animate F from a depth video of B: A.glb, sequence.json");
  struct State {
    SequenceOptions seq;
    std::string frames, base_frames, images, out, pipeline = kSequencePreset, neutral_deform;
    bool obj = false;
  };
  auto st = std::make_shared<State>();
  JobOptions& job = st->seq.job;  // SequenceOptions' defaults: a video's pipeline, pull and transfer
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("-r,--reference", job.reference, "F, A's neutral mesh")->required();
  cmd->add_option("--base-ref", job.base_reference,
                  "base points on F (absent or 'detect': found on F as 'mimic landmarks' finds them, written to the "
                  "output folder as A.base_ref.txt)");
  cmd->add_option("--camera", job.camera, "camera.json of the depth frames")->required();
  cmd->add_option("--frames", st->frames,
                  "the depth frames: a pattern whose file name's %0Nd is the frame number (depth/frame_%04d.png; the folder is taken as written), a folder, or a list file")->required();
  cmd->add_option("--base-target", st->base_frames,
                  "each frame's base points: a pattern, a folder or a list file; absent or 'detect': detected in "
                  "each frame (--images, --detector), a frame without a face going on with its points missing");
  cmd->add_option("--images", st->images,
                  "with detected base points: an intensity image per frame, registered to its depth (a pattern, a "
                  "folder or a list file); without, the depth's shading");
  cmd->add_option_function<std::string>(
      "--detector", [st](const std::string& s) { st->seq.job.detector = StrategySpec::parse(s); },
      "base-point detector spec (default dlib68; see 'mimic list detector')");
  cmd->add_option("-o,--out", st->out, "output folder: A.glb, sequence.json (and frame_NNNN.obj with --obj)")->required();
  auto* nf = cmd->add_option("--neutral-frame", st->seq.neutral_frame, "the frame B is at rest in (0-based)")
                 ->check(kNonNegative)->capture_default_str();
  auto* tn = cmd->add_option("--target-neutral", job.target_neutral, "a separate neutral depth image of B instead");
  cmd->add_option("--base-target-neutral", job.base_target_neutral, "its base points")->needs(tn);
  cmd->add_option("--camera-neutral", job.camera_neutral, "its camera.json, if not --camera's")->needs(tn);
  tn->excludes(nf);
  cmd->add_option("--rest-seconds", st->seq.rest_seconds,
                  "look this far either side of the neutral frame for frames at rest, whose base points are averaged "
                  "with its own (0: the neutral frame's alone)")
      ->check(kNonNegative)->capture_default_str()->excludes(tn);
  cmd->add_option("--fps", st->seq.fps, "frames per second of the video (the animation plays at this rate)")
      ->check(kPositive)->capture_default_str();
  cmd->add_flag("--obj", st->obj, "also write frame_NNNN.obj, one mesh per frame");
  cmd->add_option("--pipeline", st->pipeline,
                  "a preset or corr+filter+...+deform for every fit (see 'mimic list'; the options given here win over a preset's)")
      ->capture_default_str();
  add_neutral_deform_option(*cmd, st->neutral_deform);
  cmd->add_option_function<std::string>(
      "--transfer", [st](const std::string& s) { st->seq.job.transfer = StrategySpec::parse(s); },
      std::string("transfer strategy for R0 -> R1 of each frame (default ") + kSequenceTransfer + ")");
  cmd->add_option("--frame-iterations", st->seq.iterations, "fit iterations per frame, from the last frame's fit")
      ->check(kPositive)->capture_default_str();
  cmd->add_option("--frame-icp", st->seq.icp, "ICP rounds per frame aligning it onto the neutral view")
      ->check(kNonNegative)->capture_default_str();
  cmd->add_option("--neutral-icp", job.neutral_icp, "ICP rounds for the first frame")
      ->check(kNonNegative)->capture_default_str();
  cmd->add_option("--smooth-cutoff", st->seq.cutoff,
                  "cut-off of the zero-phase low-pass on the result over time, Hz (it looks 0.8 fps / cut-off frames ahead)")
      ->check(kPositive)->capture_default_str();
  add_flow_options(*cmd, job);
  cmd->add_option("--flow-cutoff", st->seq.flow_cutoff,
                  "cut-off of the zero-phase low-pass on the flow's slide over time, Hz (its own: lower it for depth noisier than the denoised frames)")
      ->check(kPositive)->capture_default_str();
  cmd->add_option("--align-points", job.align_points, "base points the head pose starts from (see 'mimic transfer --help')")
      ->capture_default_str();
  add_schedule_options(*cmd, job.schedule);
  add_depth_options(*cmd, job.depth);
  show_preset_defaults(*cmd, {{kSequencePreset, ""}});

  return {cmd, [&g, st, cmd] {
    namespace fs = std::filesystem;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
    SequenceOptions& seq = st->seq;
    resolve_pipeline(st->pipeline, seq.job, given_on(*cmd));
    if (!st->neutral_deform.empty()) seq.job.neutral_deformation = StrategySpec::parse(st->neutral_deform);
    // A preset's pull auto (the seed's) means plane on a depth image, and every frame is one.
    if (seq.job.schedule.pull == "auto") seq.job.schedule.pull = "plane";
    make_pipeline(g.registry, seq.job.pipeline);  // an unknown name fails before any file is read
    make_pipeline(g.registry, seq.job.neutral_pipeline());
    g.registry.transfer.create(seq.job.transfer);
    g.registry.detector.get(seq.job.detector.name);  // an unknown detector too
    seq.frames = list_frames(st->frames, ".png");
    if (!st->base_frames.empty() && st->base_frames != "detect") seq.base_frames = list_frames(st->base_frames, ".txt");
    if (!st->images.empty()) seq.images = list_frames(st->images, ".png");
    if (fs::exists(st->out) && !fs::is_directory(st->out)) input_error(st->out, "exists and is not a folder");
    // A run that fails or is cancelled leaves nothing, not even the output folder it made.
    struct RemoveIfEmpty {
      std::string dir;
      ~RemoveIfEmpty() {
        std::error_code ec;
        if (!dir.empty() && fs::is_empty(dir, ec)) fs::remove(dir, ec);
      }
    } made{fs::exists(st->out) ? std::string() : st->out};

    SequenceTracker tracker(g.registry, seq);
    const int n = tracker.frames();
    if (!g.quiet)
      std::fprintf(stderr, "F: %d vertices; %d frames at %g fps; neutral fitted in %.0f ms\n",
                   tracker.reference().n_vertices(), n, seq.fps, tracker.ms_neutral());
    if (!tracker.neutral().reference_detected.empty() && !g.quiet)
      std::fprintf(stderr, "F: base points found on %s by %s, as mimic landmarks finds them\n", seq.job.reference.c_str(),
                   kMeshLandmarksDetector);
    GlbAnimationWriter glb(st->out + "/A.glb", tracker.reference(), seq.fps);
    // Every output appears at the end or not at all: the frames' OBJs go to temporary files as
    // they come (the batch keeps only their names) and are renamed with A.glb and sequence.json.
    OutputBatch batch;
    std::vector<FrameReport> reports;
    FrameProgress progress(g, n);
    g_stop = 0;
    auto old = std::signal(SIGINT, [](int) { g_stop = 1; });
    const double ms_start = elapsed();
    for (int i = 0; i < n && !g_stop; ++i) {
      FrameReport r;
      const Points A = tracker.track(i, r);
      const auto tw = std::chrono::steady_clock::now();
      glb.add_frame(A);
      if (st->obj) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%04d.obj", i);
        batch.mesh(st->out + name, tracker.reference(), A);
      }
      r.ms_write = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tw).count();
      reports.push_back(r);
      progress.frame(r, i + 1, elapsed() - ms_start);
    }
    std::signal(SIGINT, old);
    if (g_stop) {
      std::cerr << "\nmimic: cancelled after " << reports.size() << " frames; nothing written\n";
      return 130;
    }
    glb.write(batch);
    batch.text(st->out + "/sequence.json", sequence_json(seq, tracker, reports, elapsed()));
    if (!tracker.neutral().reference_detected.empty()) batch.text(st->out + "/A.base_ref.txt", tracker.neutral().reference_detected);
    batch.commit();
    if (!g.quiet)
      std::fprintf(stderr, "wrote %s/A.glb and sequence.json%s: %d frames in %.1f s (%.1f frames/s end to end)\n",
                   st->out.c_str(), st->obj ? " and frame_NNNN.obj" : "", n, elapsed() / 1000.0,
                   1000.0 * n / elapsed());
    return 0;
  }};
}

}  // namespace mimic::cli
