// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This file: the iteration scheduler.
#include "mimic/fit/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <omp.h>
#include <stdexcept>

#include "mimic/core/error.hpp"
#include "fit/guard_detail.hpp"
#include "mimic/fit/plan.hpp"
#include "mimic/geometry/flips.hpp"
#include "mimic/geometry/surface_distance.hpp"

namespace mimic {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Each usable base point l with vertex v, as the vertices within `rings` rings of v (v first).
std::vector<std::pair<int, std::vector<int>>> base_patches(const Mesh& F, const BasePoints& base, int rings) {
  std::vector<std::pair<int, std::vector<int>>> out;
  for (int l : base.usable_ids())
    if (const int v = base.ref_vertex[l]; v >= 0) out.emplace_back(l, F.neighbourhood(v, rings));
  return out;
}

// The base points' constraints at this step: each patch moves by its base vertex's way toward
// the base point, so a base point pulls a small disc along instead of a single vertex (which
// would raise a spike around it).
std::vector<Constraint> base_constraints(const std::vector<std::pair<int, std::vector<int>>>& patches,
                                         const BasePoints& base, const Points& P, double step) {
  std::vector<Constraint> bc;
  for (const auto& [l, patch] : patches) {
    const Vec3 move = step * (Vec3(base.target.row(l).transpose()) - Vec3(P.row(patch.front()).transpose()));
    for (int u : patch) bc.push_back({u, Vec3(P.row(u).transpose()) + move, 1.0});
  }
  return bc;
}

void check_shape(const Points& next, const Mesh& R, int k) {
  if (next.rows() != R.n_vertices() || !next.allFinite())
    throw std::runtime_error("deformation produced " +
                             std::string(next.rows() != R.n_vertices() ? "a wrong vertex count" : "non-finite positions") +
                             " at iteration " + std::to_string(k));
}

}  // namespace

using namespace fit_detail;

double step_fraction(const std::string& rule, int k, int K) {
  const double t = static_cast<double>(k) / static_cast<double>(K);
  if (rule == "linear") return t;
  if (rule == "full") return 1.0;
  if (rule == "slides") return 1.0 - t;
  throw InputError("unknown step rule '" + rule + "' (valid: linear, full, slides)");
}

Scheduler::Scheduler(Pipeline pipeline, SchedulerOptions options)
    : p_(std::move(pipeline)), options_(std::move(options)) {
  if (!p_.correspondence || !p_.deformation) throw std::logic_error("pipeline needs a correspondence and a deformation");
  if (p_.filter_names.size() != p_.filters.size()) throw std::logic_error("one name per filter");
  if (options_.iterations < 1) throw InputError("--iterations must be at least 1");
  if (!(options_.relax > 0)) throw InputError("--relax must be positive");
  step_fraction(options_.step, 1, 1);  // validates the rule up front
  check_edge_unit(options_.edge_unit);
}

TransferResult Scheduler::run(const Mesh& F, const Target& T, const BasePoints& base, Observer* observer,
                              const Points* start, const std::vector<double>* heights) {
  const int K = options_.iterations;
  const FitLengths lengths = fit_lengths(options_, F, base);
  const double D = lengths.radius, edge_ratio = lengths.edge_ratio;
  if (start && (start->rows() != F.n_vertices() || !start->allFinite()))
    throw std::logic_error("Scheduler::run: the start shape must be finite and have F's vertex count");
  if (heights && static_cast<int>(heights->size()) != F.n_vertices())
    throw std::logic_error("Scheduler::run: one height per vertex of F");

  Mesh R = F;
  if (start) R.set_positions(*start);
  for (int v = 0; v < R.n_vertices(); ++v) R.set_base_id(v, -1);
  for (int l = 0; l < base.size(); ++l)
    if (base.ref_vertex[l] >= 0) R.set_base_id(base.ref_vertex[l], l);
  // The same F as last time (a video's frames all deform one rest shape): its factorisations
  // and intersections stand. Compared exactly, so a changed F is never mistaken for the old one.
  const Points rest = F.positions();
  TransferResult result;
  if (rest_.rows() != rest.rows() || rest_ != rest || faces_.rows() != F.n_faces()) {
    const auto t0 = Clock::now();
    rest_.resize(0, 3);  // until this F's precompute has succeeded, nothing here is F's
    faces_ = F.faces();
    // F's own intersections (a closed mouth or eyelid may touch itself) are not R's to undo.
    // One broad phase for every guard round of every iteration: the deformations keep F's
    // topology, so the tree built on F is refitted to each shape rather than rebuilt. Found on
    // the other core, with one thread (libgomp keeps a team size per thread), while the
    // deformation analyses F (its ordering runs on one); with --threads 1, after it.
    auto guard_part_of_f = [&] {
      tree_ = std::make_unique<TriangleTree>(faces_, rest);
      own_ = OwnCrossings(faces_, tree_->pairs(rest));
    };
    // (std::async's future waits in its destructor, so a throwing precompute waits for it too.)
    std::future<void> guard_part;
    tree_.reset(), own_ = OwnCrossings();
    if (options_.guard && omp_get_max_threads() > 1)
      guard_part = std::async(std::launch::async, [&] {
        omp_set_num_threads(1);
        guard_part_of_f();
      });
    p_.deformation->precompute(F);
    if (guard_part.valid()) guard_part.get();
    else if (options_.guard) guard_part_of_f();
    rest_ = rest;
    result.ms_precompute = ms_since(t0);
  }
  const Triangles& faces = faces_;
  const OwnCrossings& own = own_;
  // The base points' patches reach `base_rings` unit edges from their vertex: on a denser mesh
  // of one face, as many more rings (2 rings of the 9.4k ICT mesh are 8 of its twice subdivided
  // 148k one).
  const int rings = options_.base_rings == 0 || options_.edge_unit != "face"
                        ? options_.base_rings
                        : std::max(1, static_cast<int>(std::lround(options_.base_rings / edge_ratio)));
  const auto patches = base_patches(F, base, rings);
  if (options_.warm_start) {
    // Iteration 0 to the strategies: a full step, and no pairs.
    IterationContext ctx;
    ctx.k = 0;
    ctx.K = K;
    ctx.radius = D;
    ctx.step = 1.0;
    ctx.edge_ratio = edge_ratio;
    ctx.base = &base;
    const Points P = R.positions();
    const PointIndex mesh_index(P);
    ctx.mesh_index = &mesh_index;
    IterationReport rep;  // k = 0
    rep.step = 1.0;
    rep.radius = D;
    auto t0 = Clock::now();
    Points next = p_.deformation->solve(R, {}, base_constraints(patches, base, P, 1.0), ctx);
    check_shape(next, R, 0);
    rep.ms_deform = ms_since(t0);
    if (options_.guard && !options_.guard_once) {
      t0 = Clock::now();
      next = guarded_step(R, faces, *tree_, rest, P, next, own, options_.guard_rings, true, rep);
      rep.ms_guard = ms_since(t0);
    }
    R.set_positions(next);
    result.warm_start = rep;
  }
  const bool rms_every = options_.rms_every_iteration || (observer && observer->wants_rms());
  const int nf = static_cast<int>(p_.filters.size());
  for (int k = 1; k <= K; ++k) {
    IterationContext ctx;
    ctx.k = k;
    ctx.K = K;
    ctx.relaxed = (k == K) && options_.relax != 1.0;
    ctx.relax = ctx.relaxed ? options_.relax : 1.0;
    ctx.radius = D * ctx.relax;
    ctx.step = step_fraction(options_.step, k, K);
    ctx.edge_ratio = edge_ratio;
    ctx.base = &base;
    const Points P = R.positions();
    const PointIndex mesh_index(P);
    ctx.mesh_index = &mesh_index;

    IterationReport rep;
    rep.k = k;
    rep.radius = ctx.radius;
    rep.step = ctx.step;

    auto t0 = Clock::now();
    std::vector<Pair> pairs = p_.correspondence->find(R, T, ctx);
    for (const Pair& pr : pairs)
      if (pr.target < 0 || pr.target >= T.size() || pr.vertex < 0 || pr.vertex >= R.n_vertices())
        throw std::logic_error("correspondence strategy returned an index out of range");
    rep.ms_search = ms_since(t0);

    t0 = Clock::now();
    std::vector<char> keep(pairs.size(), 1);
    std::vector<int> status(pairs.size(), kKept);
    rep.rejected.assign(nf, 0);
    for (int f = 0; f < nf; ++f) {
      const std::vector<char> before = keep;
      p_.filters[f]->reject(R, T, ctx, pairs, keep);
      for (size_t i = 0; i < pairs.size(); ++i)
        if (before[i] && !keep[i]) status[i] = f, ++rep.rejected[f];
        else keep[i] = before[i];  // a filter may only reject
    }
    rep.ms_filter = ms_since(t0);

    t0 = Clock::now();
    // Each vertex goes a fraction `step` of the way to the mean of its kept targets.
    std::vector<Vec3> goal_sum(R.n_vertices(), Vec3::Zero());
    std::vector<int> goal_n(R.n_vertices(), 0);
    for (size_t i = 0; i < pairs.size(); ++i)
      if (keep[i]) {
        const int v = pairs[i].vertex;
        const Vec3 n = T.normals.row(pairs[i].target).transpose();
        const Vec3 q = T.points.row(pairs[i].target).transpose() + (heights ? (*heights)[v] : 0.0) * n;
        if (options_.pull == "plane") {  // the foot of p on q's tangent plane: no sliding along it
          const Vec3 p = P.row(v).transpose();
          goal_sum[v] += p + (q - p).dot(n) * n;
        } else {
          goal_sum[v] += q;
        }
        ++goal_n[v];
        ++rep.pairs_kept;
      }
    rep.pairs_found = static_cast<int>(pairs.size());
    std::vector<Constraint> pc;
    R.clear_constraints();
    for (int v = 0; v < R.n_vertices(); ++v)
      if (goal_n[v]) {
        const Vec3 p = P.row(v).transpose();
        const Vec3 q = goal_sum[v] / goal_n[v];
        pc.push_back({v, p + ctx.step * (q - p), 1.0});
        R.set_constraint(v, pc.back().position, 1.0);
      }
    Points next = p_.deformation->solve(R, pc, base_constraints(patches, base, P, ctx.step), ctx);
    check_shape(next, R, k);
    rep.ms_deform = ms_since(t0);
    if (options_.guard && (!options_.guard_once || k == K)) {
      t0 = Clock::now();
      if (options_.guard_once) {
        // What untangle leaves crossing goes back toward F, the one shape known clean. Crossings
        // only: a fit that crosses nowhere may still flip a few triangles where B's face folds
        // (the shared ground truths flip 10-36 of F's), and the guard's halvings toward F cost
        // a region its whole fit.
        // On a mesh denser than the unit edge, a crossing is more triangles deep: untangle moves
        // the rings within about a unit edge of each crossing pair along with it, and may take
        // as many more rounds as the mesh is denser (c04 at 9.4k, 37k and 148k: 32, 37 and 58).
        constexpr double kMaxDenser = 16;  // a mesh 256 times as dense as the unit edge's
        const double denser = std::min(kMaxDenser, std::max(1.0, 1.0 / edge_ratio));
        const int rings = static_cast<int>(std::lround(denser)) - 1, rounds = static_cast<int>(std::lround(100 * denser));
        int left = 0;
        next = untangle_with(F, faces, *tree_, next, rounds, &rep.untangled, &left, own, false, rings);
        if (left > 0) next = guarded_step(R, faces, *tree_, rest, rest, next, own, options_.guard_rings, false, rep);
      } else {
        next = guarded_step(R, faces, *tree_, rest, P, next, own, options_.guard_rings, true, rep);
      }
      rep.ms_guard = ms_since(t0);
    }
    R.set_positions(next);

    t0 = Clock::now();
    std::vector<char> has_pair(T.size(), 0);
    for (const Pair& pr : pairs) has_pair[pr.target] = 1;
    for (int j = 0; j < T.size(); ++j)
      if (!has_pair[j]) rep.unmatched.push_back(j);
    rep.ms_filter += ms_since(t0);  // listing the unmatched points is the filters' bookkeeping
    if (rms_every || (k == K && options_.rms_last)) {
      t0 = Clock::now();
      rep.rms = SurfaceDistance(R, next).rms(T.points);
      rep.ms_measure = ms_since(t0);
    }

    result.iterations.push_back(rep);
    result.pairs = std::move(pairs);
    result.status = std::move(status);
    if (observer && !observer->on_iteration(rep, R, T, result.pairs, result.status)) {
      result.cancelled = true;
      break;
    }
  }
  result.positions = R.positions();
  return result;
}

}  // namespace mimic
