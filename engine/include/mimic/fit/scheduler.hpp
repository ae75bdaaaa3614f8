#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header: the iteration scheduler, K rounds of correspondence -> filters -> deformation.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mimic/geometry/crossings.hpp"
#include "mimic/strategy/strategy.hpp"

namespace mimic {

struct SchedulerOptions {
  int iterations = 6;         // K
  double radius = 0.0;        // D, world units; <= 0 means radius_edges unit edges (fit_lengths)
  double radius_edges = 1.5;  // D in edges of `edge_unit`, used when radius <= 0
  // The edge that D and the deformation's weights are counted in. "face": a face mesh's nominal
  // edge, 1/13 of the spread of F's base points (BasePoints::ref_spread; the ICT face's 9.4k-vertex
  // mesh has that mean edge), whatever F's density. A denser mesh of the same face then searches
  // as far and weighs its terms alike (IterationContext::edge_ratio), and so fits alike: counted in
  // F's own edges, a fit at 16 times the vertices searched a quarter as far and its Laplacian held
  // 256 times less against the data (docs/speed.md). "mesh": F's own mean edge, as the slides
  // have it, and for a shape that is not a face. The face presets (default, two-fits, video)
  // count in "face".
  std::string edge_unit = "mesh";
  double relax = 2.0;         // factor on D at k = K (the slides' relaxed last pass); 1 = none
  // How far a constrained vertex goes toward its target point at iteration k:
  // "linear": k/K (DESIGN.md's reading), "full": all the way every time,
  // "slides": the slides' literal u = q + (k/K)(c - q), i.e. 1 - k/K of the way.
  std::string step = "linear";
  // The slides' constraint "no surface self-intersection", enforced after every deformation:
  // where the new shape crosses itself or flips a triangle that the previous one did not, the
  // vertices involved (and `guard_rings` rings around them) move only part of the way, halved
  // until the surface is clean. Intersections F already has are not R's doing and are left.
  bool guard = true;
  // Guard once, after the last iteration, instead of after every deformation: the parts that
  // cross and touch in F move together (untangle), and the guard then holds back, toward F,
  // what still crosses (crossings only, no flips). Held back at every step, a crossing region
  // stays behind for the whole fit, and its rings with it: on every shared case that fitted
  // the face's shape worse than no guard at all (docs/results.md, "A face from a depth image").
  bool guard_once = false;
  // Where a pair pulls its vertex p: "point", to the target point q (the slides); "plane", to
  // the foot of p on q's tangent plane (point-to-plane), which does not slide p along the surface.
  std::string pull = "point";
  int guard_rings = 2;
  // Before the first search, deform R with the base points alone, all the way. Nearest-point
  // searches cannot find motion along the surface (a jaw dropping under its own skin); the
  // base points know it, so they place R first and the searches then only refine it. Base
  // points that are fixed anchors (not vertices of F) take no part.
  bool warm_start = true;
  // A base point pulls the vertices within this many rings of its vertex, all by the same
  // offset: a lone pulled vertex raises a spike (and flips its fan), a patch moves smoothly.
  // 3 rings is about 1 cm on a face mesh of 10k vertices. With edge_unit "face" the rings are
  // counted in unit edges (round(base_rings / edge ratio) of F's own), so that the patch keeps
  // its size on a denser mesh of one face.
  int base_rings = 3;
  // The RMS distance from the target points to R after every iteration. It is reporting only
  // (nothing reads it to decide), and it costs about as much as an iteration's search (a box
  // tree on R and a closest point for every target point), so it is measured only when asked:
  // at every iteration with this, at the last with rms_last (the report's final_rms). An
  // observer that shows it asks for it with Observer::wants_rms.
  bool rms_every_iteration = false;
  bool rms_last = false;
};

// Why a target point has no kept pair, per filter index; see TransferResult::status.
enum : int { kKept = -1, kNoCandidate = -2 };

struct IterationReport {
  int k = 0;  // 0: the base points' warm start (no search, no pairs), when it runs
  double radius = 0.0;
  double step = 0.0;
  int pairs_found = 0;
  int pairs_kept = 0;
  std::vector<int> rejected;   // per filter, in pipeline order
  std::vector<int> unmatched;  // target points with no candidate at all, ascending
  // RMS distance from the target points to R after this iteration; NaN where not measured
  // (see SchedulerOptions::rms_every_iteration).
  double rms = std::numeric_limits<double>::quiet_NaN();
  int held_back = 0;           // vertices the guard kept from going all the way
  int untangled = 0;           // with guard_once, at the last iteration: vertices untangle moved
  int guard_rounds = 0;        // halvings the guard needed
  double ms_search = 0.0, ms_filter = 0.0, ms_deform = 0.0, ms_guard = 0.0, ms_measure = 0.0;  // measure: the rms
};

struct TransferResult {
  Points positions;  // R, #V by 3
  std::vector<IterationReport> iterations;  // 1..K
  // The base points' warm start, k = 0: its deformation and guard times and the vertices the
  // guard held back (no search, no pairs, no RMS). warm_start.step is 0 when it did not run.
  IterationReport warm_start{};
  // The last iteration's pairs, and for each its fate: kKept or the index of the filter that
  // rejected it. Target points without any pair are in iterations.back().unmatched.
  std::vector<Pair> pairs;
  std::vector<int> status;
  bool cancelled = false;
  // What depends on F alone, computed when F changes (0 when the last run's F was the same):
  // the deformation's precompute, the guard's box tree and F's own intersections, ms.
  double ms_precompute = 0.0;
};

// Sees every iteration 1..K as it ends; return false to stop the run after it.
class Observer {
 public:
  virtual ~Observer() = default;
  // Whether on_iteration needs report.rms at every iteration (it is always there at the last).
  virtual bool wants_rms() const { return false; }
  virtual bool on_iteration(const IterationReport& report, const Mesh& R, const Target& T,
                            const std::vector<Pair>& pairs, const std::vector<int>& status) = 0;
};

struct Pipeline {
  std::unique_ptr<Correspondence> correspondence;
  std::vector<std::unique_ptr<PairFilter>> filters;
  std::vector<std::string> filter_names;  // same length as filters, for reports
  std::unique_ptr<Deformation> deformation;
};

class Scheduler {
 public:
  Scheduler(Pipeline pipeline, SchedulerOptions options);
  // Runs the transfer of F onto T. T and the base points must already be in F's frame. F's
  // positions are the rest shape the deformation keeps and the guard checks flips against; R
  // starts there, or at `start` (#V by 3, F's topology) when given, as when tracking a video
  // from the previous frame's fit. What depends on F alone (the deformation's precompute, F's
  // own intersections) is computed once for a run of calls with the same F. `heights` (#V,
  // world units), when given, is how far above T's surface, along T's normal, each vertex's
  // pair pulls it: a video's frames aim at the neutral fit's own height above the neutral view,
  // so that what a frame's fit changes is the expression, not the gap the neutral fit left.
  TransferResult run(const Mesh& F, const Target& T, const BasePoints& base, Observer* observer = nullptr,
                     const Points* start = nullptr, const std::vector<double>* heights = nullptr);
  const SchedulerOptions& options() const { return options_; }

 private:
  Pipeline p_;
  SchedulerOptions options_;
  Points rest_;  // the F the deformation was last precomputed on (empty: none yet)
  Triangles faces_;
  OwnCrossings own_;  // where F crosses itself
  std::unique_ptr<TriangleTree> tree_;        // the guard's broad phase, on F's triangles
};

// Step fraction at iteration k of K for the rule `rule`; throws InputError on an unknown rule.
double step_fraction(const std::string& rule, int k, int K);

}  // namespace mimic
