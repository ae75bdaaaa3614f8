// `mimic bench`: strategy pipelines x case folders (the shared layout) x clean/noisy targets.
// Each run is a child `mimic transfer`, so the row's wall time and peak memory are the real
// program's; the child's report gives the time per phase. The do-nothing baseline (R = F) is
// always a row. Only the files a method may read go to the child; ground truth is read here.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <tuple>

#include "commands.hpp"
#include "mimic/fit/landmarks.hpp"
#include "mimic/eval/base_noise.hpp"
#include "mimic/geometry/crossings.hpp"

extern char** environ;

namespace mimic::cli {

namespace {

namespace fs = std::filesystem;

struct Row {
  std::string case_name, kind, pipeline;
  std::string mode = "fit";  // fit (R = the fit to T), a transfer strategy with two fits, or "-" (do nothing)
  bool ok = true;
  std::string error;
  Evaluation transfer;  // R vs A_expr_groundtruth
  // The fit to T against B_expr_groundtruth: R itself, or with two fits the expression fit
  // (R.fit_expression); fit_rms is then the run's own, from its report.
  ErrorStats fit;
  ShapeError fit_shape, nothing_shape;  // that fit's shape, and F's (doing nothing), against B's truth
  double fit_rms = 0;
  nlohmann::json ms = nlohmann::json::object();
  // The last repair, from the report: with two fits the transfer's (transfer_untangled,
  // transfer_held_back), else the last iteration's (untangled, held_back).
  nlohmann::json repair = nlohmann::json::object();
  double wall_ms = 0, peak_mb = 0;
};

}  // namespace

std::vector<std::string> find_folders(const std::vector<std::string>& dirs, const std::vector<std::string>& markers,
                                      const std::string& what) {
  auto is_one = [&](const fs::path& d) {
    return std::all_of(markers.begin(), markers.end(), [&](const std::string& m) { return fs::exists(d / m); });
  };
  std::string needs;
  for (const auto& m : markers) needs += (needs.empty() ? "" : " and ") + m;
  std::vector<std::string> out;
  for (const auto& d : dirs) {
    if (is_one(d)) {
      out.push_back(d);
      continue;
    }
    if (!fs::is_directory(d)) input_error(d, "not a " + what + " folder (no " + needs + ") nor a folder of them");
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(d))
      if (is_one(e.path())) found.push_back(e.path().string());
    if (found.empty()) input_error(d, "holds no " + what + " folders (none has " + needs + ")");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

static double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

RunProgress::RunProgress(const Globals& g, int runs)
    : quiet_(g.quiet), tty_(isatty(2) != 0), runs_(std::max(runs, 1)), t0_(now_s()) {}

void RunProgress::start(const std::string& what) {
  if (quiet_) return;
  const int done = started_++;
  if (!tty_) {
    std::fprintf(stderr, "run %d/%d: %s\n", started_, runs_, what.c_str());
    return;
  }
  const double elapsed = now_s() - t0_;
  char eta[32] = "";
  if (done > 0) std::snprintf(eta, sizeof eta, "  ETA %.0f s", elapsed / done * (runs_ - done));
  const int width = 20, fill = width * done / runs_;
  std::fprintf(stderr, "\r\033[K[%s%s] run %d/%d  %s%s", std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(),
               started_, runs_, what.c_str(), eta);
  std::fflush(stderr);
}

void RunProgress::clear() {
  if (!quiet_ && tty_ && started_ > 0) std::fprintf(stderr, "\r\033[K");
}

void RunProgress::finish() { clear(); }

int run_child(const std::vector<std::string>& args, const std::string& log, double& wall_ms, double& peak_mb) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + args[0]);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  peak_mb = ru.ru_maxrss / 1024.0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

namespace {

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}
std::string f0(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", v);
  return b;
}

}  // namespace

Command add_bench(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("bench", "run pipelines over case folders and tabulate errors and times");
  struct State {
    std::vector<std::string> cases, pipelines{kDefaultPreset}, kinds{"clean", "noisy"};
    std::vector<std::string> transfers{"fit"};
    std::string out = "bench", keep;
    std::string align = "rigid", align_points = "auto";
    SchedulerOptions schedule;
    double unit_mm = 1000.0;
    int face_vertices = -1;  // the shape measure's face (face_subset)
    double base_noise = 0.0;  // pixels; 0: the base points as the case gives them
    std::uint32_t base_noise_seed = 1;
    bool detect = false;  // B's base points detected (dlib68) rather than the case's
    bool detect_ref = false;  // A's too (mimic landmarks), once a case
    bool points_only = false;  // measure the detected points, run nothing
    int depth_smooth = 0;  // the depth images' denoising, pixels (DepthOptions::smooth)
    JobOptions flow;       // its flow_* options, for the two-fit runs
    std::string neutral_deform;  // theirs too (JobOptions::neutral_deformation), over a preset's
    SequenceBench seq;
  };
  auto st = std::make_shared<State>();
  // Options that apply to one kind of bench only; given with the other they would change nothing.
  std::vector<const CLI::Option*> sequence_only, still_only;
  auto* cases = cmd->add_option("--cases", st->cases, "case folders, or folders of them (the ../shared/data/faces layout)");
  auto* seqs = cmd->add_option("--sequences", st->seq.dirs,
                               "depth-video folders, or folders of them (the ../shared/data/sequences layout): "
                               "runs `mimic sequence` on each instead of still cases");
  cases->excludes(seqs);
  sequence_only = {
      cmd->add_option("--bases", st->seq.bases, "with --sequences: which base points (landmarks/<name>/; detect: none given, A's and every frame's found)")->capture_default_str(),
      cmd->add_option("--depth", st->seq.depth, "with --sequences: which depth frames (depth/<name>/)")->capture_default_str(),
      cmd->add_option("--repeat", st->seq.repeat, "with --sequences: play each sequence this many times over (memory test)")
          ->check(CLI::PositiveNumber)->capture_default_str(),
      cmd->add_option("--sequence-args", st->seq.variants,
                      "with --sequences: extra `mimic sequence` options, one run per value (e.g. '--frame-iterations 2')")};
  // For both kinds of run: where the tables go, the kept results.
  cmd->add_option("-o,--out", st->out, "writes <out>.md and <out>.json")->capture_default_str();
  cmd->add_option("--keep", st->keep, "keep each result mesh (and its report) in this folder");
  const size_t before_still = cmd->get_options().size();
  cmd->add_option("-p,--pipeline", st->pipelines, "pipelines corr+filter+...+deform; repeat for several")->capture_default_str();
  cmd->add_option("--targets", st->kinds, "which targets: clean, noisy")->check(CLI::IsMember({"clean", "noisy"}))->capture_default_str();
  cmd->add_option("--transfer", st->transfers,
                  "modes: fit (R = the fit to T), or a transfer strategy run on the case's neutral image too")
      ->capture_default_str();
  cmd->add_option("--align", st->align, "alignment for every run")->check(CLI::IsMember({"none", "rigid", "similarity"}))->capture_default_str();
  cmd->add_option("--align-points", st->align_points, "base points the alignment uses (see 'mimic transfer --help')")
      ->capture_default_str();
  add_schedule_options(*cmd, st->schedule, true);  // auto reaches each child transfer as it is
  add_face_option(*cmd, st->face_vertices);
  cmd->add_option("--base-noise", st->base_noise,
                  "move every target base point by Gaussian noise of this sigma in pixels of the depth image and look "
                  "it up there, as a landmark detector's point (0: the case's base points as they are)")
      ->check(kNonNegative)->capture_default_str();
  cmd->add_option("--base-noise-seed", st->base_noise_seed, "the seed of --base-noise (each file draws its own stream)")
      ->capture_default_str();
  cmd->add_flag("--detect-ref", st->detect_ref,
               "find A's base points on each case's A_neutral.obj (as 'mimic landmarks' does) instead of reading "
               "A_landmarks.txt");
  cmd->add_flag("--detect", st->detect,
               "detect B's base points (dlib68, on a shading of each depth image) instead of reading the case's");
  cmd->add_flag("--points-only", st->points_only,
               "with --detect and/or --detect-ref: only measure the detected points against the case's (the table of "
               "distances per point name), run no transfer (a detector's seconds, not a bench's minutes)");
  cmd->add_option("--depth-smooth", st->depth_smooth, "each run's --depth-smooth (see 'mimic transfer --help')")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  add_flow_options(*cmd, st->flow);  // the two-fit runs' (see 'mimic transfer --help')
  add_gate_options(*cmd, st->flow);
  add_neutral_deform_option(*cmd, st->neutral_deform);
  show_preset_defaults(*cmd, {{kDefaultPreset, ""}});
  // Everything from -p on, the schedule options included, is for still cases only.
  const auto all = cmd->get_options();
  still_only.assign(all.begin() + before_still, all.end());
  cmd->add_option("--unit-mm", st->unit_mm, "millimetres per world unit")->capture_default_str();

  return {cmd, [&g, st, cmd, cases, seqs, sequence_only, still_only] {
    if (!seqs->count() && !cases->count()) throw InputError("bench needs --cases or --sequences");
    for (const CLI::Option* o : seqs->count() ? still_only : sequence_only)
      if (o->count() > 0)
        throw InputError(o->get_name() + (seqs->count() ? " applies to still cases (--cases), not to --sequences"
                                                        : " applies to --sequences, not to still cases (--cases)"));
    check_align_points(*cmd, st->align);
    if (seqs->count()) {
      st->seq.out = st->out, st->seq.keep = st->keep, st->seq.unit_mm = st->unit_mm;
      return bench_sequences(g, st->seq);
    }
    if (st->points_only && !st->detect && !st->detect_ref)
      throw InputError("--points-only measures detected points, and there are none: add --detect and/or --detect-ref");
    if (cmd->count("--base-noise-seed") > 0 && !(st->base_noise > 0))
      throw InputError("--base-noise-seed seeds the noise of --base-noise, and there is none");
    // Each pipeline as it runs: a preset brings its schedule, and the options given here win.
    // Of a plan's JobOptions only the pipeline, the schedule, the depth's smoothing and the
    // neutral deformation are its own.
    JobOptions given;
    given.schedule = st->schedule, given.depth.smooth = st->depth_smooth;
    if (!st->neutral_deform.empty()) given.neutral_deformation = StrategySpec::parse(st->neutral_deform);
    std::vector<JobOptions> plans;
    for (const auto& p : st->pipelines) {
      JobOptions plan = given;
      resolve_pipeline(p, plan, given_on(*cmd));
      make_pipeline(g.registry, plan.pipeline);  // fail early
      make_pipeline(g.registry, plan.neutral_pipeline());
      plans.push_back(plan);
    }
    for (const auto& t : st->transfers)
      if (t != "fit") g.registry.transfer.create(StrategySpec::parse(t));
    const std::vector<std::string> cases = find_folders(st->cases, {"A_neutral.obj"}, "case");
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    const fs::path work = st->keep.empty() ? fs::temp_directory_path() / ("mimic-bench-" + std::to_string(getpid()))
                                           : fs::path(st->keep);
    fs::create_directories(work);
    const double mm = st->unit_mm;
    std::vector<Row> rows;
    nlohmann::json baselines = nlohmann::json::object();

    std::unique_ptr<Detector> detector, mesh_detector;  // with --detect, --detect-ref: made once
    PointAccuracy accuracy;  // of what they found
    RunProgress progress(g, st->points_only ? 0 : static_cast<int>(cases.size() * st->kinds.size() * st->pipelines.size() * st->transfers.size()));
    // A detector that finds no face fails that case's runs (the table says why), as a run that
    // fails does; the bench goes on.
    auto fail_runs = [&](const std::string& name, const std::string& kind, const std::string& why) {
      for (const auto& p : st->pipelines)
        for (const auto& t : st->transfers) {
          progress.start(name + " " + kind + " " + p);
          Row r{name, kind, p, t};
          r.ok = false;
          r.error = why;
          progress.clear();
          if (!g.quiet) std::cerr << name << " " << kind << " " << p << ": " << why << std::endl;
          rows.push_back(r);
        }
    };
    for (const auto& dir : cases) {
      const std::string name = fs::path(dir).filename().string();
      const Mesh A_truth = read_mesh(dir + "/A_expr_groundtruth.obj");
      const Mesh B_truth = read_mesh(dir + "/B_expr_groundtruth.obj");
      if (std::ifstream cj(dir + "/case.json"); cj) baselines[name] = nlohmann::json::parse(cj)["baselines_mm"];
      std::string base_ref = dir + "/A_landmarks.txt";
      if (st->detect_ref) {  // once a case: every run of it reads the same file
        if (!mesh_detector) mesh_detector = g.registry.detector.create(StrategySpec::parse(kMeshLandmarksDetector));
        const Mesh A = read_mesh(dir + "/A_neutral.obj");
        const MeshLandmarks m = find_mesh_landmarks(A, *mesh_detector);
        if (!m.found) {
          for (const auto& kind : st->kinds) fail_runs(name, kind, dir + "/A_neutral.obj: mimic landmarks finds no face on it (--detect-ref)");
          continue;
        }
        const auto& names = base_point_names();
        base_ref = (work / (name + "-A-base.txt")).string();
        std::ofstream(base_ref) << reference_base_text({names.begin(), names.end()}, m.vertex, m.points, "found by --detect-ref");
        BasePoints truth;
        read_reference_base(dir + "/A_landmarks.txt", A, truth);
        accuracy.add("A", name, m.points, truth.ref_anchor, st->unit_mm);
      }
      for (const auto& kind : st->kinds) {
        const std::string sfx = kind == "noisy" ? "_noisy" : "";
        JobOptions job;
        job.reference = dir + "/A_neutral.obj";
        job.target = dir + "/B_expr_depth" + sfx + ".png";
        job.camera = dir + "/camera.json";
        job.base_reference = base_ref;
        job.base_target = dir + "/B_landmarks" + sfx + ".txt";
        job.align = st->align;
        job.align_points = st->align_points;
        std::string base_neutral = dir + "/B_landmarks_neutral.txt";
        if (st->base_noise > 0) {
          // A detector's points, written where the children read them; the run's own alignment
          // (load_inputs below) sees the same ones.
          const Camera cam = read_camera(job.camera);
          auto perturb = [&](const std::string& file, const std::string& as) {
            const std::string stream = name + "/" + fs::path(file).filename().string(), out = (work / as).string();
            std::ofstream(out) << base_pixels_text(
                noisy_base_pixels(file, cam, st->base_noise, st->base_noise_seed, stream, "--base-noise"));
            return out;
          };
          job.base_target = perturb(job.base_target, name + "-" + kind + "-base.txt");
          base_neutral = perturb(base_neutral, name + "-neutral-base.txt");
        }
        if (st->detect) job.base_target = base_neutral = "detect";
        if (st->detect && !detector) detector = g.registry.detector.create(job.detector);
        // For the fit RMS: T in F's frame, as the child sees it.
        std::optional<Inputs> loaded;
        try {
          loaded = load_inputs(job, nullptr, detector.get());
        } catch (const InputError& e) {
          if (!st->detect) throw;  // the case's own files are broken: nothing to compare
          fail_runs(name, kind, e.what());
          continue;
        }
        const Inputs& in = *loaded;
        if (in.detection) {  // each detected pixel's point in the depth, against the case's own (camera frame)
          const DepthImage depth = read_depth_png(job.target);
          const Camera cam = read_camera(job.camera);
          Points found(in.detection->pixels.rows(), 3);
          for (int l = 0; l < found.rows(); ++l)
            found.row(l) = depth_pixel_point(depth, cam, in.detection->pixels(l, 0), in.detection->pixels(l, 1)).transpose();
          BasePoints truth;
          read_target_base(dir + "/B_landmarks" + sfx + ".txt", truth);
          accuracy.add("B", name + " " + kind, found, truth.target, 1000.0);  // the camera frame is in metres
        }
        if (st->points_only) continue;
        check_same_topology(in.F, job.reference, A_truth, dir + "/A_expr_groundtruth.obj");
        check_same_topology(in.F, job.reference, B_truth, dir + "/B_expr_groundtruth.obj");
        const Points F = in.F.positions();
        if (!baselines[name].contains("truth")) {  // what A's own expression does to F's triangles
          const Evaluation truth = evaluate(in.F, A_truth.positions(), A_truth.positions(), &F, nullptr, 1.0 / mm);
          baselines[name]["truth"] = {{"flipped_triangles", truth.flipped},
                                      {"self_intersections_introduced", truth.self_intersections_introduced}};
        }
        const std::vector<int> face = face_subset(st->face_vertices, B_truth.n_vertices(), "--face-vertices");
        const ShapeError nothing_shape = shape_error(F, B_truth.positions(), face);
        // R against A's truth; the fit (R itself unless given) against B's, with its RMS to T as
        // this process aligned T, which is the run's own alignment for a single fit.
        auto judge = [&](Row& r, const Points& R, const Points* fit = nullptr) {
          r.transfer = evaluate(in.F, R, A_truth.positions(), &F, fit ? nullptr : &in.T, 1.0 / mm, face);
          r.fit = error_stats(fit ? *fit : R, B_truth.positions());
          r.fit_shape = shape_error(fit ? *fit : R, B_truth.positions(), face);
          r.nothing_shape = nothing_shape;
          r.fit_rms = r.transfer.fit_rms;
        };
        Row none{name, kind, "do-nothing", "-"};
        judge(none, F);
        rows.push_back(none);
        for (const auto& p : st->pipelines)
        for (const auto& t : st->transfers) {
          Row r{name, kind, p, t};
          const std::string stem = (work / (name + "-" + kind + "-" + std::to_string(&p - &st->pipelines[0]) + "-" +
                                            std::to_string(&t - &st->transfers[0]))).string();
          const JobOptions& plan = plans[&p - &st->pipelines[0]];
          const PipelineSpec& spec = plan.pipeline;
          const SchedulerOptions& so = plan.schedule;
          std::vector<std::string> args{self, "-q"};
          if (g.threads > 0) args.insert(args.end(), {"--threads", std::to_string(g.threads)});
          args.insert(args.end(), {"transfer", "-r", job.reference, "-t", job.target, "--camera", job.camera,
                                   "--base-ref", job.base_reference, "--base-target", job.base_target, "--pipeline", spec.str(),
                                   "--align", st->align, "-o", stem + ".obj", "-k", std::to_string(so.iterations),
                                   "--relax", std::to_string(so.relax), "--step", so.step});
          if (t != "fit")
            args.insert(args.end(), {"--target-neutral", dir + "/B_neutral_depth.png", "--base-target-neutral",
                                     base_neutral, "--transfer", t, "--flow-spacing", std::to_string(st->flow.flow_spacing),
                                     "--flow-prior", std::to_string(st->flow.flow_prior), "--flow-rounds",
                                     std::to_string(st->flow.flow_rounds), "--gate",
                                     std::to_string(st->flow.gate.still) + "," + std::to_string(st->flow.gate.moved),
                                     "--gate-rings", std::to_string(st->flow.gate.rings)});
          if (t != "fit" && !plan.neutral_deformation.name.empty())
            args.insert(args.end(), {"--neutral-deform", plan.neutral_deformation.str()});
          if (!so.guard) args.push_back("--no-guard");
          if (so.guard && so.guard_once) args.push_back("--guard-once");
          if (!so.warm_start) args.push_back("--no-warm-start");
          args.insert(args.end(), {"--base-rings", std::to_string(so.base_rings)});
          args.insert(args.end(), {"--pull", so.pull});
          args.insert(args.end(), {"--edge-unit", so.edge_unit});
          // Only what applies: the child refuses options that cannot (see 'mimic transfer').
          if (st->align != "none") args.insert(args.end(), {"--align-points", st->align_points});
          if (so.guard) args.insert(args.end(), {"--guard-rings", std::to_string(so.guard_rings)});
          if (so.radius > 0) args.insert(args.end(), {"--radius", std::to_string(so.radius)});
          else args.insert(args.end(), {"--radius-edges", std::to_string(so.radius_edges)});
          if (so.rms_every_iteration) args.push_back("--rms-every-iteration");
          args.insert(args.end(), {"--depth-smooth", std::to_string(plan.depth.smooth)});
          if (t != "fit") args.push_back("--rms");  // the two-fit rows' fit rms is the run's own (below)
          progress.start(name + " " + kind + " " + p + (t == "fit" ? "" : " => " + t));
          const int code = run_child(args, stem + ".log", r.wall_ms, r.peak_mb);
          if (code != 0) {
            progress.clear();
            std::ifstream log(stem + ".log");
            std::string line, last;
            while (std::getline(log, line)) last = line;
            r.ok = false;
            r.error = "exit " + std::to_string(code) + ": " + last;
          } else {
            std::ifstream rep(stem + ".report.json");
            const nlohmann::json report = nlohmann::json::parse(rep), &totals = report["totals"];
            r.ms = totals["ms"];
            const nlohmann::json& last = report["iterations"].back();
            r.repair = t == "fit" ? nlohmann::json{{"untangled", last.value("untangled", 0)}, {"held_back", last.value("held_back", 0)}}
                                  : nlohmann::json{{"untangled", report.value("transfer_untangled", 0)},
                                                   {"held_back", report.value("transfer_held_back", 0)}};
            if (t == "fit") {
              judge(r, read_mesh(stem + ".obj").positions());
            } else {
              // Two fits: R is on A's face, so B's truth judges the expression fit R1, and T's
              // RMS is the one the run measured, with T aligned onto the neutral view as it was.
              const Points R1 = read_mesh(stem + ".fit_expression.obj").positions();
              judge(r, read_mesh(stem + ".obj").positions(), &R1);
              r.fit_rms = totals["final_rms"].get<double>();
            }
          }
          if (!g.quiet)
            std::cerr << name << " " << kind << " " << p << (t == "fit" ? "" : " => " + t) << ": "
                      << (r.ok ? "fit shape " + shape_text(r.fit_shape, mm) + " mm | transfer " + evaluation_line(r.transfer, mm) + " | " + f0(r.wall_ms) + " ms" : r.error)
                      << std::endl;
          rows.push_back(r);
        }
      }
    }
    if (st->keep.empty()) fs::remove_all(work);

    // ---- the table and the JSON ----
    // The shape leads: the raw distances after it are dominated by where B's head sits.
    std::string md =
        "| case | T | pipeline | transfer | fit shape all (mm) | fit shape face (mm) | do-nothing shape all (mm) | "
        "do-nothing shape face (mm) | transfer all (mm) | transfer moving (mm) | fit all (mm) | fit rms (mm) | "
        "flips | new self-x | load | align | search | filter | deform | guard | measure | transfer | total (ms) | peak (MB) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    // The settings of a run, so that a table made from this file can say what it shows: at the
    // top those every run shared, and in a row those of its own where a preset changed them.
    auto settings_of = [&](const JobOptions& plan) {
      const SchedulerOptions& so = plan.schedule;
      return nlohmann::json{{"depth_smooth", plan.depth.smooth}, {"neutral_deform", plan.neutral_deformation.str()},
          {"align", st->align}, {"align_points", st->align_points}, {"iterations", so.iterations},
          {"radius", so.radius}, {"radius_edges", so.radius_edges}, {"edge_unit", so.edge_unit}, {"relax", so.relax}, {"step", so.step},
          {"pull", so.pull}, {"guard", so.guard}, {"guard_once", so.guard && so.guard_once}, {"guard_rings", so.guard_rings}, {"warm_start", so.warm_start},
          {"base_rings", so.base_rings}, {"base_noise", st->base_noise}, {"base_noise_seed", st->base_noise_seed},
          {"flow_spacing", st->flow.flow_spacing}, {"flow_prior", st->flow.flow_prior}, {"flow_rounds", st->flow.flow_rounds},
          {"gate", {st->flow.gate.still, st->flow.gate.moved}}, {"gate_rings", st->flow.gate.rings},
          {"detect", st->detect}, {"detect_ref", st->detect_ref}};
    };
    const nlohmann::json settings = settings_of(given);
    std::map<std::string, std::pair<std::string, nlohmann::json>> planned;  // pipeline as given -> as run
    for (size_t i = 0; i < plans.size(); ++i)
      planned[st->pipelines[i]] = {plans[i].pipeline.str(), settings_of(plans[i])};
    nlohmann::json js = {{"settings", settings}, {"rows", nlohmann::json::array()}, {"baselines_mm", baselines}};
    auto ms = [](const Row& r, const char* k) { return r.ms.contains(k) ? r.ms[k].get<double>() : 0.0; };
    struct Mean {
      double shape = 0, shape_face = 0, nothing = 0, nothing_face = 0;
      double t_all = 0, t_mov = 0, fit = 0, rms = 0, wall = 0, peak = 0;
      int flips = 0, selfx = 0, n = 0, n_face = 0, failed = 0;
    };
    // A face figure, or a dash where the mesh has no face subset.
    auto face_cell = [mm](const ErrorStats& s) { return s.count > 0 ? f2(s.mean * mm) : std::string("–"); };
    using Key = std::tuple<std::string, std::string, std::string>;  // pipeline, mode, target
    std::map<Key, Mean> means;
    std::vector<Key> order;
    for (const Row& r : rows) {
      const Key key{r.pipeline, r.mode, r.kind};
      if (!means.count(key)) order.push_back(key);
      Mean& m = means[key];
      if (!r.ok) {
        ++m.failed;
        md += "| " + r.case_name + " | " + r.kind + " | " + r.pipeline + " | " + r.mode + " | failed: " + r.error +
              " ||||||||||||||||||||\n";
        js["rows"].push_back(
            {{"case", r.case_name}, {"target", r.kind}, {"pipeline", r.pipeline}, {"mode", r.mode}, {"error", r.error}});
        continue;
      }
      const Evaluation& e = r.transfer;
      md += "| " + r.case_name + " | " + r.kind + " | " + r.pipeline + " | " + r.mode + " | " +
            f2(r.fit_shape.all.mean * mm) + " | " + face_cell(r.fit_shape.face) + " | " +
            f2(r.nothing_shape.all.mean * mm) + " | " + face_cell(r.nothing_shape.face) + " | " + f2(e.all.mean * mm) + " | " +
            f2(e.moving.mean * mm) + " | " + f2(r.fit.mean * mm) + " | " + f2(r.fit_rms * mm) + " | " +
            std::to_string(e.flipped) + " | " + std::to_string(e.self_intersections_introduced) + " | " + f0(ms(r, "load")) + " | " + f0(ms(r, "align")) +
            " | " + f0(ms(r, "search")) + " | " + f0(ms(r, "filter")) + " | " + f0(ms(r, "deform")) + " | " +
            f0(ms(r, "guard")) + " | " + f0(ms(r, "measure")) + " | " + f0(ms(r, "transfer")) + " | " + f0(r.wall_ms) + " | " + f0(r.peak_mb) + " |\n";
      nlohmann::json row = {{"case", r.case_name}, {"target", r.kind}, {"pipeline", r.pipeline}, {"mode", r.mode},
                            {"transfer", evaluation_json(e, mm)},
                            {"fit", {{"of", r.mode == "fit" || r.mode == "-" ? "R" : "R.fit_expression"},
                                     {"shape", shape_json(r.fit_shape, mm)},
                                     {"shape_do_nothing", shape_json(r.nothing_shape, mm)},
                                     {"mean_mm", r.fit.mean * mm}, {"p95_mm", r.fit.p95 * mm},
                                     {"max_mm", r.fit.max * mm}, {"rms_mm", r.fit_rms * mm}}},
                            {"ms", r.ms}, {"wall_ms", r.wall_ms}, {"peak_mb", r.peak_mb}};
      if (!r.repair.empty()) row["repair"] = r.repair;
      if (const auto it = planned.find(r.pipeline); it != planned.end()) {
        if (it->second.first != r.pipeline) row["pipeline_spec"] = it->second.first;  // a preset
        if (it->second.second != settings) row["settings"] = it->second.second;
      }
      js["rows"].push_back(row);
      m.shape += r.fit_shape.all.mean * mm, m.nothing += r.nothing_shape.all.mean * mm;
      if (r.fit_shape.face.count > 0)
        m.shape_face += r.fit_shape.face.mean * mm, m.nothing_face += r.nothing_shape.face.mean * mm, ++m.n_face;
      m.t_all += e.all.mean * mm, m.t_mov += e.moving.mean * mm, m.fit += r.fit.mean * mm, m.rms += r.fit_rms * mm;
      m.wall += r.wall_ms, m.peak = std::max(m.peak, r.peak_mb);
      m.flips += e.flipped, m.selfx += e.self_intersections_introduced, ++m.n;
    }
    md += "\n**Means** over the cases (flips and self-intersections introduced: totals; peak: max)\n\n"
          "| T | pipeline | transfer | fit shape all (mm) | fit shape face (mm) | do-nothing shape all (mm) | "
          "do-nothing shape face (mm) | transfer all (mm) | transfer moving (mm) | fit all (mm) | fit rms (mm) | flips | "
          "self-x introduced | wall (ms) | peak (MB) | failed |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    js["means"] = nlohmann::json::array();
    for (const auto& key : order) {
      const Mean& m = means[key];
      const auto& [pipeline, mode, target] = key;
      const double n = std::max(m.n, 1), nf = std::max(m.n_face, 1);
      const std::string face = m.n_face ? f2(m.shape_face / nf) : "–", nothing_face = m.n_face ? f2(m.nothing_face / nf) : "–";
      md += "| " + target + " | " + pipeline + " | " + mode + " | " + f2(m.shape / n) + " | " + face + " | " +
            f2(m.nothing / n) + " | " + nothing_face + " | " + f2(m.t_all / n) + " | " + f2(m.t_mov / n) + " | " +
            f2(m.fit / n) + " | " + f2(m.rms / n) + " | " + std::to_string(m.flips) + " | " + std::to_string(m.selfx) +
            " | " + f0(m.wall / n) + " | " + f0(m.peak) + " | " + std::to_string(m.failed) + " |\n";
      nlohmann::json mean = {{"target", target}, {"pipeline", pipeline}, {"mode", mode},
                             {"fit_shape_all_mm", m.shape / n}, {"do_nothing_shape_all_mm", m.nothing / n},
                             {"transfer_all_mm", m.t_all / n},
                             {"transfer_moving_mm", m.t_mov / n}, {"fit_all_mm", m.fit / n}, {"fit_rms_mm", m.rms / n},
                             {"flips", m.flips}, {"self_intersections_introduced", m.selfx}, {"wall_ms", m.wall / n},
                             {"peak_mb", m.peak}, {"failed", m.failed}};
      if (m.n_face) mean.update({{"fit_shape_face_mm", m.shape_face / nf}, {"do_nothing_shape_face_mm", m.nothing_face / nf}});
      js["means"].push_back(mean);
    }
    md += "\n**Baselines** from each case.json (mean, mm)\n\n| case | do-nothing all | do-nothing moving | "
          "identity gap all | identity gap moving |\n|---|---|---|---|---|\n";
    for (const auto& [name, b] : baselines.items())
      md += "| " + name + " | " + f2(b["do_nothing_full_face"]["mean"]) + " | " + f2(b["do_nothing_active"]["mean"]) +
            " | " + f2(b["identity_gap_full_face"]["mean"]) + " | " + f2(b["identity_gap_active"]["mean"]) + " |\n";
    if (!accuracy.empty()) md += accuracy.markdown(), js["detected_points"] = accuracy.json();
    OutputBatch batch;
    batch.text(st->out + ".md", md);
    batch.text(st->out + ".json", js.dump(1) + "\n");
    batch.commit();
    progress.finish();
    if (!g.quiet) std::cerr << "wrote " << st->out << ".md and " << st->out << ".json\n";
    std::cout << md;
    for (const Row& r : rows)
      if (!r.ok) return 1;
    return 0;
  }};
}

}  // namespace mimic::cli
