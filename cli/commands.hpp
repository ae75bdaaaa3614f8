#pragma once
// The subcommands of `mimic`. Each adds itself to the app and returns how to run it.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>

#include "mimic/eval/evaluation.hpp"
#include "mimic/fit/job.hpp"
#include "mimic/fit/presets.hpp"
#include "mimic/strategy/registry.hpp"

namespace mimic::cli {

struct Command {
  CLI::App* app = nullptr;     // the subcommand
  std::function<int()> run;  // runs it; returns the exit code
};

struct Globals {
  Registry registry;
  int threads = 0;  // 0: OpenMP's default
  bool quiet = false, verbose = false;
};

Command add_transfer(CLI::App& app, Globals& g);
Command add_list(CLI::App& app, Globals& g);
Command add_eval(CLI::App& app, Globals& g);
Command add_bench(CLI::App& app, Globals& g);
Command add_picture(CLI::App& app, Globals& g);
Command add_sequence(CLI::App& app, Globals& g);
Command add_view(CLI::App& app, Globals& g);
Command add_landmarks(CLI::App& app, Globals& g);

// An evaluation as JSON (keys *_mm, in millimetres: `mm` per world unit) and as one line.
nlohmann::json evaluation_json(const Evaluation& e, double mm);
std::string evaluation_line(const Evaluation& e, double mm);
nlohmann::json shape_json(const ShapeError& s, double mm);  // all_mean_mm, ..., face_mean_mm (with a face)
std::string shape_text(const ShapeError& s, double mm);     // "all 4.123, face 3.456", mm

// For numeric options that must not be negative: CLI::NonNegativeNumber's message would spell
// out the largest double as the upper bound.
inline const CLI::Validator kNonNegative(
    [](std::string& text) -> std::string {
      double v = 0;
      if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
      return v < 0 ? "must not be negative (got " + text + ")" : std::string();
    },
    "NONNEGATIVE");
// For numeric options that must be above 0 (K, D, a stride). NaN is refused too: it compares
// false with every bound, and CLI::PositiveNumber let it through (--radius nan ran with the default D).
inline const CLI::Validator kPositive(
    [](std::string& text) -> std::string {
      double v = 0;
      if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
      return v > 0 ? std::string() : "must be positive (got " + text + ")";
    },
    "POSITIVE");
// --face-vertices N into `n` (-1 unless given): the shape measure's face, ids 0..N-1 (face_subset).
inline void add_face_option(CLI::App& cmd, int& n) {
  cmd.add_option("--face-vertices", n,
                 "the shape measure's face is vertex ids 0..N-1 (0: none); default: the ICT narrow face, ids 0..6705, "
                 "on a mesh of the ICT topology (9409 vertices), none on another")
      ->check(kNonNegative);
}

// Whether the user gave `cmd` an option (by any of its names): their options win over a preset's.
inline std::function<bool(const std::string&)> given_on(const CLI::App& cmd) {
  return [&cmd](const std::string& option) { return cmd.count(option) > 0; };
}

// Each of `dirs` that holds every file in `markers`, else the sorted subfolders that do (the
// shared data's layout: a folder of cases). InputError names a folder that is neither.
std::vector<std::string> find_folders(const std::vector<std::string>& dirs, const std::vector<std::string>& markers,
                                      const std::string& what);

// Runs argv as a child with stderr to `log`; returns its exit code, fills its wall time and peak memory.
int run_child(const std::vector<std::string>& args, const std::string& log, double& wall_ms, double& peak_mb);

// `mimic bench --sequences`: each sequence x base-point kind x variant through a child `mimic sequence`.
struct SequenceBench {
  std::vector<std::string> dirs, bases{"noisy", "detector"}, variants;
  std::string depth = "noisy", out, keep;
  int repeat = 1;
  double unit_mm = 1000.0;
};
int bench_sequences(const Globals& g, const SequenceBench& opt);

// `mimic bench --detect` / `--detect-ref`: how far each detected base point lies from the case's
// own (B_landmarks*.txt: camera frame; A_landmarks.txt: F's), in mm, per view and per point name.
class PointAccuracy {
 public:
  // One view's points: `found` and `truth` #L by 3 in one frame (NaN rows: missing), `unit_mm`
  // millimetres per unit of it.
  void add(const std::string& side, const std::string& view, const Points& found, const Points& truth, double unit_mm);
  bool empty() const { return views_.empty(); }
  // A markdown section (median, mean and worst per point name, per side) and its JSON.
  std::string markdown() const;
  nlohmann::json json() const;

 private:
  struct View {
    std::string side, name;
    std::vector<double> mm;  // per point, NaN where either is missing
  };
  std::vector<View> views_;
};

// `mimic bench`'s progress over its runs: on a terminal one line, redrawn in place, with a bar,
// the run in hand and the ETA; elsewhere a plain line as each run starts; nothing with --quiet.
class RunProgress {
 public:
  RunProgress(const Globals& g, int runs);
  void start(const std::string& what);  // a run begins
  void clear();   // before another line goes to stderr: a terminal's bar line is wiped first
  void finish();  // all runs done
 private:
  bool quiet_, tty_;
  int runs_, started_ = 0;
  double t0_;
};

// Of `names`, the nearest to `word` (a misspelling's fix), or "" when none is near.
std::string nearest(const std::string& word, const std::vector<std::string>& names);
// After a parse error: the first word of argv that names no subcommand or no option of its
// command, as a message with the nearest valid one ("--tagret is not an option of 'mimic
// transfer'; did you mean --target?"); "" when every word is known.
std::string misspelt_word(const CLI::App& app, int argc, const char* const* argv);
// Before any work: InputError naming `option` unless `path` can be written at the end: a result
// mesh's format (`mesh`) or a folder, under a folder that exists or can be made, writable.
void check_output_path(const std::string& path, const char* option, bool mesh);
// After every option of `cmd` is added: each option a preset sets shows, as its default, what
// runs[0].preset sets (else the command's own), and in its help what each preset of `runs` sets
// and when it runs ("with --target-neutral"), so that help shows what a run without them does.
struct PresetRun {
  const char* preset;
  const char* when;  // "" for runs[0]
};
void show_preset_defaults(CLI::App& cmd, const std::vector<PresetRun>& runs);

// --threads, --quiet and --verbose, into `g`: on the app, and on each subcommand so that they
// may come before or after it.
inline void add_global_options(CLI::App& app, Globals& g) {
  app.add_option("--threads", g.threads, "worker threads (0: all cores)")->check(kNonNegative);
  app.add_flag("-q,--quiet", g.quiet, "no progress on stderr");
  app.add_flag("-v,--verbose", g.verbose, "more detail on stderr");
}

// Options shared by every command that runs transfers. With `pull_auto`, --pull also takes (and
// defaults to) auto, which the command resolves from its target.
void add_schedule_options(CLI::App& cmd, SchedulerOptions& s, bool pull_auto = false);
void add_depth_options(CLI::App& cmd, DepthOptions& d);
// --flow-spacing, --flow-prior, --flow-rounds (JobOptions::flow_*), in that order.
std::vector<CLI::Option*> add_flow_options(CLI::App& cmd, JobOptions& job);
// --gate, --gate-rings (JobOptions::gate): a still's two fits only (a video has no gate yet).
std::vector<CLI::Option*> add_gate_options(CLI::App& cmd, JobOptions& job);
// --neutral-deform, as text in `spec`: the caller parses it into JobOptions::neutral_deformation
// once the pipeline is resolved, over what a preset set.
CLI::Option* add_neutral_deform_option(CLI::App& cmd, std::string& spec);
// InputError naming --camera or a depth option of `cmd` given while `target` is not a depth image (.png).
void check_depth_options(const CLI::App& cmd, const std::string& target);
// InputError if `cmd` was given --align-points while `align` is none.
void check_align_points(const CLI::App& cmd, const std::string& align);

}  // namespace mimic::cli
