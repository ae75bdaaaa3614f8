// `mimic transfer`: one run, files in, files out.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "mimic/fit/landmarks.hpp"
#include "svg.hpp"

namespace mimic::cli {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;

// Progress on stderr, one line per iteration; snapshots; Ctrl-C stops after the iteration.
class Progress final : public Observer {
 public:
  Progress(const Globals& g, const Inputs& in, int K, bool svg, const std::vector<std::string>& filters)
      : g_(g), in_(in), K_(K), svg_(svg), filters_(filters) {}

  // The snapshots show the RMS of every iteration; the progress lines show it where it is known.
  bool wants_rms() const override { return svg_; }

  bool on_iteration(const IterationReport& r, const Mesh& R, const Target& T, const std::vector<Pair>& pairs,
                    const std::vector<int>& status) override {
    if (!g_.quiet) {
      char head[160];
      std::snprintf(head, sizeof head, "%siteration %d/%d  D=%.4g  step=%.3f  pairs %d  kept %d", label.c_str(), r.k, K_, r.radius,
                    r.step, r.pairs_found, r.pairs_kept);
      std::string line = head;
      for (size_t f = 0; f < r.rejected.size(); ++f) line += "  " + filters_[f] + " -" + std::to_string(r.rejected[f]);
      char tail[160];
      std::snprintf(tail, sizeof tail, "  held %d", r.held_back);
      line += tail;
      if (std::isfinite(r.rms)) {
        std::snprintf(tail, sizeof tail, "  rms %.4g", r.rms);
        line += tail;
      }
      std::snprintf(tail, sizeof tail, "  (search %.0f, filter %.0f, deform %.0f, guard %.0f ms)", r.ms_search,
                    r.ms_filter, r.ms_deform, r.ms_guard);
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
  std::string label;  // "neutral fit, " or "expression fit, " when there are two

 private:
  const Globals& g_;
  const Inputs& in_;
  int K_;
  bool svg_;
  std::vector<std::string> filters_;
};

}  // namespace

void add_schedule_options(CLI::App& cmd, SchedulerOptions& s, bool pull_auto) {
  cmd.add_option("-k,--iterations", s.iterations, "K, the number of iterations")->check(kPositive)->capture_default_str();
  cmd.add_option("--radius", s.radius, "D, the search radius, world units (default: --radius-edges edges)")
      ->check(kPositive);
  cmd.add_option("--radius-edges", s.radius_edges, "D in edges of --edge-unit, when --radius is not given")
      ->check(kPositive)->capture_default_str();
  cmd.add_option("--edge-unit", s.edge_unit,
                 "the edge D and the deformation's weights are counted in: face (1/13 of the spread of F's base "
                 "points, a face mesh's nominal edge, so that a denser mesh of one face fits alike) or mesh (F's "
                 "mean edge, as the slides have it)")
      ->check(CLI::IsMember({"face", "mesh"}))->capture_default_str();
  cmd.add_option("--relax", s.relax, "factor on D and on strategies' bounds at the last iteration (1: none)")
      ->check(kPositive)->capture_default_str();
  cmd.add_option("--step", s.step, "how far vertices go per iteration: linear (k/K), full, slides (the literal formula)")
      ->check(CLI::IsMember({"linear", "full", "slides"}))->capture_default_str();
  if (pull_auto) s.pull = "auto";
  cmd.add_option("--pull", s.pull,
                 std::string("where a pair pulls its vertex: point (to q) or plane (to q's tangent plane)") +
                     (pull_auto ? "; auto: plane for a depth image, point for a cloud or mesh" : ""))
      ->check(pull_auto ? CLI::IsMember({"auto", "point", "plane"}) : CLI::IsMember({"point", "plane"}))
      ->capture_default_str();
  cmd.add_option("--guard-rings", s.guard_rings, "rings of neighbours the guard holds back with a crossing vertex")
      ->check(kNonNegative)->capture_default_str();
  cmd.add_flag("!--no-guard", s.guard, "let the surface cross itself (the guard holds back vertices that would)");
  cmd.add_flag("--guard-once", s.guard_once,
               "guard once, after the last iteration (untangle, then hold back what still crosses), not after every deformation");
  cmd.add_flag("!--no-warm-start", s.warm_start, "do not deform with the base points alone before the first search");
  cmd.add_option("--base-rings", s.base_rings, "a base point pulls its vertex and its neighbours out to this many edges of --edge-unit (mesh: this many rings)")
      ->check(kNonNegative)->capture_default_str();
  cmd.add_flag("--rms", s.rms_last,
               "measure the RMS distance from the target's points to R at the end (the report's final_rms; "
               "reporting only, about as costly as an iteration's search)");
  cmd.add_flag("--rms-every-iteration", s.rms_every_iteration,
               "measure the RMS distance to the target after every iteration (reporting only)");
  // Each of these pairs would accept its second option and change nothing.
  cmd.parse_complete_callback([&cmd] {
    if (cmd.count("--radius") > 0 && cmd.count("--radius-edges") > 0)
      throw CLI::ValidationError("--radius-edges", "D is given by --radius, so --radius-edges cannot apply: give one of them");
    if (cmd.count("--no-guard") > 0 && cmd.count("--guard-rings") > 0)
      throw CLI::ValidationError("--guard-rings", "says how far the guard holds back, and --no-guard switches it off");
  });
}

void show_preset_defaults(CLI::App& cmd, const std::vector<PresetRun>& runs) {
  // Per option: what each preset sets, in the order of `runs`.
  std::vector<std::pair<std::string, std::vector<std::pair<size_t, std::string>>>> set;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Preset* p = find_preset(runs[i].preset);
    if (!p) throw std::logic_error(std::string("show_preset_defaults: no preset ") + runs[i].preset);
    for (const auto& [option, value] : preset_options(*p)) {
      if (option == "--pipeline") continue;
      auto at = std::find_if(set.begin(), set.end(), [&](const auto& e) { return e.first == option; });
      if (at == set.end()) at = set.insert(set.end(), {option, {}});
      at->second.emplace_back(i, value);
    }
  }
  for (const auto& [option, values] : set) {
    CLI::Option* o = cmd.get_option_no_throw(option);
    if (!o) continue;
    const std::string own = o->get_default_str();
    std::string note;
    for (size_t i = 0; i < runs.size(); ++i) {
      const auto it = std::find_if(values.begin(), values.end(), [i](const auto& v) { return v.first == i; });
      std::string what;  // a value, a flag, or the command's own
      if (it != values.end()) what = it->second.empty() ? "turns it on" : "sets " + it->second;
      else what = own.empty() ? "leaves it off" : "keeps " + own;
      if (i == 0 && it != values.end() && !it->second.empty()) o->default_str(it->second);
      note += (note.empty() ? "" : "; ") + std::string(runs[i].when) + (*runs[i].when ? ", " : "") + "preset '" +
              runs[i].preset + "' " + what;
    }
    if (!own.empty()) note += "; with a spec as --pipeline (no preset): " + own;
    o->description(o->get_description() + " (" + note + ")");
  }
}

void check_align_points(const CLI::App& cmd, const std::string& align) {
  if (cmd.count("--align-points") > 0 && align == "none")
    throw InputError("--align-points picks the base points the alignment uses, and --align none asks for none");
}

void check_depth_options(const CLI::App& cmd, const std::string& target) {
  for (const char* option : {"--camera", "--stride", "--depth-min", "--depth-max", "--roi", "--depth-smooth"})
    if (cmd.count(option) > 0 && extension(target) != ".png")
      throw InputError(std::string(option) + " applies to a depth image (.png), and " +
                       (target.empty() ? std::string("there is no --target") : target + " is not one"));
}

void add_depth_options(CLI::App& cmd, DepthOptions& d) {
  cmd.add_option("--stride", d.stride, "depth images: keep every n-th pixel in u and v")->check(kPositive)->capture_default_str();
  cmd.add_option("--depth-min", d.min_depth, "depth images: drop pixels nearer than this, metres");
  cmd.add_option("--depth-max", d.max_depth, "depth images: drop pixels farther than this, metres");
  cmd.add_option("--depth-smooth", d.smooth,
                 "depth images: each pixel's depth and normal from a plane fitted over this many pixels either side "
                 "(0: as read)")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  cmd.add_option_function<std::vector<int>>(
         "--roi", [&d](const std::vector<int>& r) { std::copy(r.begin(), r.end(), d.roi.begin()); },
         "depth images: region u0 v0 u1 v1 (pixels, half-open)")
      ->expected(4)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

CLI::Option* add_neutral_deform_option(CLI::App& cmd, std::string& spec) {
  return cmd.add_option("--neutral-deform", spec,
                        "the neutral fit's deformation strategy spec, where it is not the expression's (default: the "
                        "preset's, else --deform's)");
}

std::vector<CLI::Option*> add_flow_options(CLI::App& cmd, JobOptions& job) {
  return {cmd.add_option("--flow-spacing", job.flow_spacing,
                         "follow the skin's motion along itself from B's neutral view to the expression's depth: nodes "
                         "this many edges apart (the fit's --edge-unit; 0: off); the slide is low-passed over as far")
              ->check(kNonNegative)
              ->capture_default_str(),
          cmd.add_option("--flow-prior", job.flow_prior, "each flow node's pull toward the fits' motion, a fraction of its points' weight")
              ->check(kPositive)
              ->capture_default_str(),
          cmd.add_option("--flow-rounds", job.flow_rounds, "point-to-plane rounds of the flow per expression")
              ->check(kPositive)
              ->capture_default_str()};
}

std::vector<CLI::Option*> add_gate_options(CLI::App& cmd, JobOptions& job) {
  return {cmd.add_option_function<std::vector<double>>(
                 "--gate",
                 [&job](const std::vector<double>& v) {
                   if (v[0] < 0 || v[1] <= v[0])
                     throw CLI::ValidationError("--gate", "wants STILL,MOVED with 0 <= STILL < MOVED");
                   job.gate.still = v[0], job.gate.moved = v[1];
                 },
                 "two fits: keep the transfer only where B's depth moved: unchanged within STILL point spacings of "
                 "the neutral view's surface, moved from MOVED on (0,MOVED: off)")
              ->expected(2)
              ->delimiter(',')
              ->default_str("0,3"),
          cmd.add_option("--gate-rings", job.gate.rings, "rings of F the moved region grows by")
              ->check(kNonNegative)
              ->capture_default_str()};
}

Command add_transfer(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("transfer", "fit the reference mesh F to the target T and write R");
  struct State {
    JobOptions job;
    std::string out, svg_dir, corr, deform, neutral_deform, pipeline;
    std::vector<std::string> filters;
  };
  auto st = std::make_shared<State>();
  // A later option overrides an earlier one, so a script can append to a base command line.
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("-r,--reference", st->job.reference, "F, the reference mesh (.obj .ply .off .stl .om)")->required();
  cmd->add_option("-t,--target", st->job.target, "T: a depth PNG (with --camera), a cloud (.ply .xyz) or a mesh")->required();
  cmd->add_option("--camera", st->job.camera, "camera.json with fx fy cx cy width height depth_scale");
  cmd->add_option("--base-ref", st->job.base_reference,
                  "base points on F: 'i name vertex x y z', 'x y z' or vertex ids; absent or 'detect': found on F by "
                  "--detector, as 'mimic landmarks' finds them, and written beside -o as <stem>.base_ref.txt");
  cmd->add_option("--base-target", st->job.base_target,
                  "base points on T: 'i name vertex visible x y z', 'x y z' or pixels 'u v'; absent or 'detect': "
                  "found by --detector in --image, or in a shading of the depth");
  cmd->add_option("--image", st->job.image, "an intensity image registered to the depth target (IR or colour PNG, "
                  "its size), to detect T's base points in");
  cmd->add_option_function<std::string>(
      "--detector", [st](const std::string& s) { st->job.detector = StrategySpec::parse(s); },
      "base-point detector spec (default dlib68; see 'mimic list detector')");
  cmd->add_option("-o,--out", st->out, "R, the result mesh; its extension picks the format")->required();
  cmd->add_option("--corr", st->corr, "correspondence strategy spec, in place of the pipeline's (see 'mimic list')");
  cmd->add_option("--filter", st->filters, "pair filter spec, in order, in place of the pipeline's; repeat for several; 'none' for none")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--deform", st->deform, "deformation strategy spec, in place of the pipeline's");
  cmd->add_option("--pipeline", st->pipeline,
                  std::string("a preset (see 'mimic list'; the options given here win over its) or corr+filter+...+deform; "
                              "without it the preset ") + kDefaultPreset + " (with --target-neutral: " + kTwoFitsDefaultPreset + ")");
  cmd->add_option("--align", st->job.align, "bring T into F's frame from the base points")
      ->check(CLI::IsMember({"none", "rigid", "similarity"}))->capture_default_str();
  cmd->add_option("--align-points", st->job.align_points,
                  "base points the alignment uses: auto (the nose and eye corners by name, else all), all, "
                  "or ids and name patterns, e.g. 'nose*,*eye*corner*,3'")
      ->capture_default_str();
  auto* icp = cmd->add_option("--icp", st->job.icp, "refine the alignment by this many rounds of trimmed rigid ICP on F")
      ->check(kNonNegative);
  cmd->add_option("--target-neutral", st->job.target_neutral,
                  "B without the expression (any head pose): fit both, then transfer the change onto F");
  // The options of the two-fit mode, each with what it does there, for the error without it.
  std::vector<std::pair<const CLI::Option*, const char*>> neutral_only{
      {cmd->add_option("--base-target-neutral", st->job.base_target_neutral,
                       "base points on the neutral target (absent or 'detect': detected, as --base-target)"),
       "it gives the neutral image's base points"},
      {cmd->add_option("--image-neutral", st->job.image_neutral, "an intensity image registered to the neutral depth"),
       "it is the neutral image's intensity image"},
      {cmd->add_option("--camera-neutral", st->job.camera_neutral, "its camera.json, if not --camera's"),
       "it is the neutral image's camera"},
      {cmd->add_option_function<std::string>(
           "--transfer", [st](const std::string& s) { st->job.transfer = StrategySpec::parse(s); },
           "transfer strategy spec for R0 -> R1 (default displacement; see 'mimic list transfer')"),
       "it puts the change from the neutral fit to the expression fit onto F"},
      {add_neutral_deform_option(*cmd, st->neutral_deform), "it deforms the neutral fit"},
      {cmd->add_flag("!--no-track", st->job.track, "with a neutral target: fit the expression by deforming F, not R0"),
       "it makes the expression fit start from F instead of the neutral fit"},
      {cmd->add_option("--neutral-icp", st->job.neutral_icp,
                       "with a neutral target: rounds of point-to-plane ICP aligning the expression view onto it (0: base points only)")
           ->check(kNonNegative)
           ->capture_default_str(),
       "it aligns the expression view onto the neutral one"},
      {cmd->add_option("--untangle-rounds", st->job.untangle_rounds,
                       "with a neutral target: rounds of moving the transferred result's crossing parts together before "
                       "the guard holds back what still crosses (0: hold back only)")
           ->check(kNonNegative)
           ->capture_default_str(),
       "it repairs the transfer of the change onto F"}};
  const char* const slide = "it follows the skin's motion from the neutral view to the expression";
  for (CLI::Option* o : add_flow_options(*cmd, st->job)) neutral_only.emplace_back(o, slide);
  for (CLI::Option* o : add_gate_options(*cmd, st->job)) neutral_only.emplace_back(o, "it keeps the change between the two fits where B moved");
  cmd->add_option("--svg", st->svg_dir, "write one SVG per iteration into this folder (xy projection), and the last one as a PNG too");
  add_schedule_options(*cmd, st->job.schedule, true);
  add_depth_options(*cmd, st->job.depth);
  show_preset_defaults(*cmd, {{kDefaultPreset, ""}, {kTwoFitsDefaultPreset, "with --target-neutral"}});

  return {cmd, [&g, st, cmd, icp, neutral_only] {
    JobOptions& job = st->job;
    // Whether R can be written, before the fit rather than after it.
    check_output_path(st->out, "-o", true);
    if (!st->svg_dir.empty()) check_output_path(st->svg_dir, "--svg", false);
    // An option that cannot apply is refused, not dropped: the user expects it to change the run.
    if (!job.has_neutral())
      for (const auto& [option, what] : neutral_only)
        if (option->count() > 0)
          throw InputError(option->get_name() + " needs --target-neutral: " + what +
                           ", and without a neutral image there is a single fit");
    // The depth options (and --camera) also read the neutral view, which may be the depth image.
    check_depth_options(*cmd, extension(job.target) == ".png" || !job.has_neutral() ? job.target : job.target_neutral);
    const char* fallback = job.has_neutral() ? kTwoFitsDefaultPreset : kDefaultPreset;
    resolve_pipeline(st->pipeline.empty() ? fallback : st->pipeline, job, given_on(*cmd));
    // Each part given on its own replaces the pipeline's; a --deform the neutral fit's too,
    // unless --neutral-deform gives that.
    if (!st->corr.empty()) job.pipeline.correspondence = StrategySpec::parse(st->corr);
    if (!st->deform.empty()) job.pipeline.deformation = StrategySpec::parse(st->deform), job.neutral_deformation = {};
    if (!st->neutral_deform.empty()) job.neutral_deformation = StrategySpec::parse(st->neutral_deform);
    if (cmd->count("--filter") > 0) {
      job.pipeline.filters.clear();
      for (const auto& f : st->filters)
        if (f != "none") job.pipeline.filters.push_back(StrategySpec::parse(f));
    }
    // A depth image sees its surface along the line of sight only, so a pair pulls along the
    // normal there and does not slide the surface; a cloud or a mesh (the slides' example) is
    // pulled to its points. Measured on the 12 shared targets: docs/results.md, "How the defaults were chosen".
    if (job.schedule.pull == "auto") job.schedule.pull = extension(job.target) == ".png" ? "plane" : "point";
    check_align_points(*cmd, job.align);
    if (icp->count() > 0 && job.align == "none")
      throw InputError("--icp refines the alignment of T to F, and --align none asks for none: "
                       "give --align rigid or similarity, or drop --icp");
    // Build the strategies first: an unknown name or parameter fails before any file is read.
    make_pipeline(g.registry, job.pipeline);
    if (job.has_neutral()) {
      g.registry.transfer.create(job.transfer);
      make_pipeline(g.registry, job.neutral_pipeline());
    }
    // The detector reads its model (dlib68: 100 MB, about 2 s) only when a view has no base points.
    std::unique_ptr<Detector> detector;
    if (job.detects() || (job.has_neutral() && job.neutral_view().detects())) detector = g.registry.detector.create(job.detector);
    OutputBatch batch;  // writes nothing until commit
    std::unique_ptr<Detector> mesh_detector;
    if (job.detects_reference()) mesh_detector = g.registry.detector.create(StrategySpec::parse(kMeshLandmarksDetector));
    Inputs in = load_inputs(job, nullptr, detector.get(), mesh_detector.get());
    std::unique_ptr<Inputs> neutral;
    if (job.has_neutral()) {
      neutral = std::make_unique<Inputs>(load_inputs(job.neutral_view(), &in, detector.get()));
      align_to_neutral(in, *neutral, job);
      merge_unmoved_detections(in, *neutral);
    }
    auto describe = [&](const Inputs& x, const char* what) {
      if (g.quiet) return;
      for (const auto& w : x.warnings) std::cerr << "warning: " << w << "\n";
      if (x.detection)
        std::fprintf(stderr, "%s: base points detected by %s in %s (score %.2f, %.0f ms)\n", what, x.detection->detector.c_str(),
                     x.detection->on.c_str(), x.detection->score, x.detection->ms);
      std::fprintf(stderr, "%s: %d points; base points: %zu usable of %d; alignment (%s): scale %.4g, "
                   "base-point rms %.4g -> %.4g (%d of %d inliers)\n",
                   what, x.T.size(), x.base.usable_ids().size(), x.base.size(), x.alignment.method.c_str(),
                   x.alignment.transform.scale, x.alignment.rms_before, x.alignment.rms_after, x.alignment.inliers,
                   x.alignment.pairs);
    };
    if (!g.quiet) std::fprintf(stderr, "F: %d vertices, %d triangles\n", in.F.n_vertices(), in.F.n_faces());
    if (!in.reference_detected.empty() && !g.quiet)
      std::fprintf(stderr, "F: base points found on %s by %s, as mimic landmarks finds them\n", job.reference.c_str(),
                   kMeshLandmarksDetector);
    if (neutral) describe(*neutral, "T (neutral)");
    describe(in, neutral ? "T (expression)" : "T");
    std::vector<std::string> filter_names;
    for (const auto& f : job.pipeline.filters) filter_names.push_back(f.name);
    Progress progress(g, in, job.schedule.iterations, !st->svg_dir.empty(), filter_names);
    g_interrupted = 0;
    auto old = std::signal(SIGINT, [](int) { g_interrupted = 1; });
    const JobResult result = run_job(g.registry, job, in, neutral.get(), &progress, [&](const char* fit) {
      if (neutral) progress.label = std::string(fit) + " fit, ";
    });
    std::signal(SIGINT, old);
    if (result.cancelled()) {
      std::cerr << "mimic: cancelled; nothing written\n";
      return 130;
    }
    add_outputs(batch, st->out, job, in, neutral.get(), result);
    for (size_t i = 0; i < progress.snapshots.size(); ++i) {
      char name[48];
      std::snprintf(name, sizeof name, "/iteration_%02zu.svg", i + 1);
      batch.text(st->svg_dir + name, progress.snapshots[i]);
      // The last one also as a PNG, the picture of the result that a page or a slide takes.
      if (i + 1 == progress.snapshots.size())
        batch.text(st->svg_dir + std::string(name).replace(std::strlen(name) - 3, 3, "png"), svg_to_png(progress.snapshots[i], 2.0));
    }
    batch.commit();
    if (!g.quiet)
      std::fprintf(stderr, "wrote %s (+ .correspondence.csv, .displacement.csv, .report.json%s%s) in %.0f ms\n",
                   st->out.c_str(), neutral ? ", .fit_neutral, .fit_expression" : "",
                   in.detection || (neutral && neutral->detection) ? ", the detected base points" : "", result.ms_total);
    return 0;
  }};
}

}  // namespace mimic::cli
