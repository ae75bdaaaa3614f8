// `mimic transfer`: one run, files in, files out.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "svg.hpp"

namespace mimic::cli {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;

// Progress on stderr, one line per iteration; snapshots; Ctrl-C stops after the iteration.
class Progress final : public Observer {
 public:
  Progress(const Globals& g, const Inputs& in, int K, bool svg, const std::vector<std::string>& filters)
      : g_(g), in_(in), K_(K), svg_(svg), filters_(filters) {}

  bool on_iteration(const IterationReport& r, const Mesh& R, const Target& T, const std::vector<Pair>& pairs,
                    const std::vector<int>& status) override {
    if (!g_.quiet) {
      char head[160];
      std::snprintf(head, sizeof head, "iteration %d/%d  D=%.4g  step=%.3f  pairs %d  kept %d", r.k, K_, r.radius,
                    r.step, r.pairs_found, r.pairs_kept);
      std::string line = head;
      for (size_t f = 0; f < r.rejected.size(); ++f) line += "  " + filters_[f] + " -" + std::to_string(r.rejected[f]);
      char tail[160];
      std::snprintf(tail, sizeof tail, "  held %d  rms %.4g  (search %.0f, filter %.0f, deform %.0f, guard %.0f ms)",
                    r.held_back, r.rms, r.ms_search, r.ms_filter, r.ms_deform, r.ms_guard);
      line += tail;
      line += r.unmatched.size() <= 40 || g_.verbose
                  ? "\n    no correspondence: " + format_ranges(r.unmatched)
                  : "\n    no correspondence: " + std::to_string(r.unmatched.size()) + " points";
      std::cerr << line << std::endl;
    }
    if (svg_) snapshots.push_back(iteration_svg(r, K_, in_.F, R, T, in_.base, pairs, status));
    return !g_interrupted;
  }
  std::vector<std::string> snapshots;

 private:
  const Globals& g_;
  const Inputs& in_;
  int K_;
  bool svg_;
  std::vector<std::string> filters_;
};

}  // namespace

void add_schedule_options(CLI::App& cmd, SchedulerOptions& s) {
  cmd.add_option("-k,--iterations", s.iterations, "K, the number of iterations")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--radius", s.radius, "D, the search radius, world units (default: --radius-edges mean edges of F)");
  cmd.add_option("--radius-edges", s.radius_edges, "D in mean edge lengths of F, when --radius is not given")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--relax", s.relax, "factor on D and on strategies' bounds at the last iteration (1: none)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--step", s.step, "how far vertices go per iteration: linear (k/K), full, slides (the literal formula)")
      ->check(CLI::IsMember({"linear", "full", "slides"}))->capture_default_str();
  cmd.add_flag("!--no-guard", s.guard, "let the surface cross itself (the guard holds back vertices that would)");
}

void add_depth_options(CLI::App& cmd, DepthOptions& d) {
  cmd.add_option("--stride", d.stride, "depth images: keep every n-th pixel in u and v")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--depth-min", d.min_depth, "depth images: drop pixels nearer than this, metres");
  cmd.add_option("--depth-max", d.max_depth, "depth images: drop pixels farther than this, metres");
  cmd.add_option_function<std::vector<int>>(
         "--roi", [&d](const std::vector<int>& r) { std::copy(r.begin(), r.end(), d.roi.begin()); },
         "depth images: region u0 v0 u1 v1 (pixels, half-open)")
      ->expected(4)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

Command add_transfer(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("transfer", "fit the reference mesh F to the target T and write R");
  struct State {
    JobOptions job;
    std::string out, svg_dir, corr = "ratio", deform = "laplacian", pipeline;
    std::vector<std::string> filters{"crossing"};
  };
  auto st = std::make_shared<State>();
  // A later option overrides an earlier one, so a script can append to a base command line.
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("-r,--reference", st->job.reference, "F, the reference mesh (.obj .ply .off .stl .om)")->required();
  cmd->add_option("-t,--target", st->job.target, "T: a depth PNG (with --camera), a cloud (.ply .xyz) or a mesh")->required();
  cmd->add_option("--camera", st->job.camera, "camera.json with fx fy cx cy width height depth_scale");
  cmd->add_option("--base-ref", st->job.base_reference, "base points on F: 'i name vertex x y z', 'x y z' or vertex ids")->required();
  cmd->add_option("--base-target", st->job.base_target, "base points on T: 'i name vertex visible x y z', 'x y z' or pixels 'u v'")->required();
  cmd->add_option("-o,--out", st->out, "R, the result mesh; its extension picks the format")->required();
  cmd->add_option("--corr", st->corr, "correspondence strategy spec (see 'mimic list')")->capture_default_str();
  cmd->add_option("--filter", st->filters, "pair filter spec, in order; repeat for several; 'none' for none")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->capture_default_str();
  cmd->add_option("--deform", st->deform, "deformation strategy spec")->capture_default_str();
  cmd->add_option("--pipeline", st->pipeline, "the whole pipeline as corr+filter+...+deform (overrides --corr/--filter/--deform)");
  cmd->add_option("--align", st->job.align, "bring T into F's frame from the base points")
      ->check(CLI::IsMember({"none", "rigid", "similarity"}))->capture_default_str();
  cmd->add_option("--svg", st->svg_dir, "write one SVG per iteration into this folder (xy projection)");
  add_schedule_options(*cmd, st->job.schedule);
  add_depth_options(*cmd, st->job.depth);

  return {cmd, [&g, st] {
    JobOptions& job = st->job;
    if (!st->pipeline.empty()) {
      job.pipeline = PipelineSpec::parse(st->pipeline);
    } else {
      job.pipeline.correspondence = StrategySpec::parse(st->corr);
      job.pipeline.deformation = StrategySpec::parse(st->deform);
      job.pipeline.filters.clear();
      for (const auto& f : st->filters)
        if (f != "none") job.pipeline.filters.push_back(StrategySpec::parse(f));
    }
    const auto t0 = std::chrono::steady_clock::now();
    // Build the pipeline first: an unknown strategy or parameter fails before any file is read.
    Scheduler scheduler(make_pipeline(g.registry, job.pipeline), job.schedule);
    OutputBatch batch;  // checks the output format before the run, writes nothing until commit
    Inputs in = load_inputs(job);
    if (!g.quiet) {
      for (const auto& w : in.warnings) std::cerr << "warning: " << w << "\n";
      std::fprintf(stderr, "F: %d vertices, %d triangles; T: %d points; base points: %zu usable of %d\n",
                   in.F.n_vertices(), in.F.n_faces(), in.T.size(), in.base.usable_ids().size(), in.base.size());
      std::fprintf(stderr, "alignment (%s): scale %.4g, base-point rms %.4g -> %.4g (%d of %d inliers)\n",
                   in.alignment.method.c_str(), in.alignment.transform.scale, in.alignment.rms_before,
                   in.alignment.rms_after, in.alignment.inliers, in.alignment.pairs);
    }
    Progress progress(g, in, job.schedule.iterations, !st->svg_dir.empty(), [&] {
      std::vector<std::string> n;
      for (const auto& f : job.pipeline.filters) n.push_back(f.name);
      return n;
    }());
    g_interrupted = 0;
    auto old = std::signal(SIGINT, [](int) { g_interrupted = 1; });
    TransferResult result = scheduler.run(in.F, in.T, in.base, &progress);
    std::signal(SIGINT, old);
    if (result.cancelled) {
      std::cerr << "mimic: cancelled after iteration " << result.iterations.size() << "; nothing written\n";
      return 130;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    add_outputs(batch, st->out, job, in, result, ms);
    for (size_t i = 0; i < progress.snapshots.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/iteration_%02zu.svg", i + 1);
      batch.text(st->svg_dir + name, progress.snapshots[i]);
    }
    batch.commit();
    if (!g.quiet)
      std::fprintf(stderr, "wrote %s (+ .correspondence.csv, .displacement.csv, .report.json) in %.0f ms\n",
                   st->out.c_str(), ms);
    return 0;
  }};
}

}  // namespace mimic::cli
