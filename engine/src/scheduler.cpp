#include "mimic/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <omp.h>
#include <stdexcept>

#include "mimic/error.hpp"
#include "mimic/metrics.hpp"
#include "mimic/surface_distance.hpp"

namespace mimic {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
// Brings `crossing`, the intersecting pairs of the shape last tested that are not in `allowed`
// (sorted), up to date for X, where only the triangles in `changed` (marked in `changed_mark`)
// have a corner that moved: a pair's status can change only if one of its triangles moved.
// `found` are X's intersecting pairs involving `changed`.
void update_crossings(std::vector<std::pair<int, int>>& crossing, const std::vector<char>& changed_mark,
                      const std::vector<std::pair<int, int>>& found, const std::vector<std::pair<int, int>>& allowed) {
  crossing.erase(std::remove_if(crossing.begin(), crossing.end(),
                                [&](const auto& pr) { return changed_mark[pr.first] || changed_mark[pr.second]; }),
                 crossing.end());
  for (const auto& pr : found)
    if (!std::binary_search(allowed.begin(), allowed.end(), pr)) crossing.push_back(pr);
}

// Moves from `prev` toward `next` as far as the surface stays clean: no intersecting pair of
// triangles outside `allowed` (sorted) and no triangle flipped against the rest shape `rest`
// that `prev` had not flipped already (when `check_flips`). Returns the shape and counts the
// vertices held back.
Points guarded_step(const Mesh& mesh, const Triangles& faces, TriangleTree& tree, const Points& rest, const Points& prev,
                    const Points& next, const std::vector<std::pair<int, int>>& allowed, int rings,
                    bool check_flips, IterationReport& rep) {
  const int n = mesh.n_vertices(), nf = static_cast<int>(faces.rows());
  Eigen::VectorXd alpha = Eigen::VectorXd::Ones(n);
  const auto& m = mesh.openmesh();
  // The defects of X, the shape last tested, kept up to date from round to round rather than
  // searched for on the whole mesh: a triangle's flip, and a pair's crossing, can change only
  // where a vertex moved, and after the first round few do. The first round tests everything:
  // prev need not be clean, and on the faces every vertex moves anyway.
  Points X;
  std::vector<std::pair<int, int>> crossing;  // X's intersecting pairs outside `allowed`
  std::vector<char> flipped(nf, 0);           // triangles X flipped that prev had not
  std::vector<char> flipped_prev(nf, 0);      // triangles prev had flipped already
  if (check_flips)
    for (int f : flipped_triangles(faces, rest, prev)) flipped_prev[f] = 1;
  // A few halvings, then the vertices still involved stop where they were; that ends in a clean
  // surface (at worst prev itself, which was clean), within kMaxRounds in practice.
  constexpr int kHalvings = 3, kMaxRounds = 40;
  std::unique_ptr<MovingTriangles> moving;  // from round 1 on
  for (int round = 0;; ++round) {
    const Points Y = prev + alpha.asDiagonal() * (next - prev);
    // Compared exactly: a triangle left out keeps its status because its corners are the same.
    std::vector<char> moved(n, 0), changed_mark(nf, 0);
    for (int v = 0; v < n; ++v) moved[v] = round == 0 || Y.row(v) != X.row(v);
    std::vector<int> changed;  // the triangles with a corner moved from X to Y
    for (int f = 0; f < nf; ++f)
      if (moved[faces(f, 0)] || moved[faces(f, 1)] || moved[faces(f, 2)]) changed.push_back(f), changed_mark[f] = 1;
    X = Y;

    // Round 0 searches the whole mesh with the tree refitted to X, later rounds what moved.
    if (round == 0) {
      update_crossings(crossing, changed_mark, tree.pairs(X), allowed);
    } else {
      if (!moving) moving = std::make_unique<MovingTriangles>(faces, X);  // on round 1's shape
      else moving->move(X, changed);
      update_crossings(crossing, changed_mark, moving->pairs_involving(X, changed), allowed);
    }
    if (check_flips) {
      Triangles sub(changed.size(), 3);
      for (size_t i = 0; i < changed.size(); ++i) sub.row(i) = faces.row(changed[i]);
      for (int f : changed) flipped[f] = 0;
      for (int i : flipped_triangles(sub, rest, X))  // rows of sub
        flipped[changed[i]] = !flipped_prev[changed[i]];
    }

    std::vector<char> bad(n, 0);
    bool any = false;
    for (const auto& pr : crossing)
      for (int f : {pr.first, pr.second})
        for (int c = 0; c < 3; ++c) bad[faces(f, c)] = 1, any = true;
    for (int f = 0; f < nf; ++f)
      if (flipped[f])
        for (int c = 0; c < 3; ++c) bad[faces(f, c)] = 1, any = true;
    if (!any || round == kMaxRounds) {
      rep.guard_rounds = round;
      rep.held_back = static_cast<int>((alpha.array() < 1.0).count());
      return any ? prev : X;  // rather no step than a crossing one
    }
    for (int r = 0; r < rings; ++r) {
      std::vector<char> grown = bad;
      for (auto vh : m.vertices())
        if (bad[vh.idx()])
          for (auto nb : m.vv_range(vh)) grown[nb.idx()] = 1;
      bad.swap(grown);
    }
    for (int v = 0; v < n; ++v)
      if (bad[v]) alpha[v] = round < kHalvings ? 0.5 * alpha[v] : 0.0;
  }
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

Points guard_toward(const Mesh& F, const Points& from, const Points& to, int rings, bool check_flips, int* held_back) {
  const Triangles faces = F.faces();
  IterationReport rep;
  TriangleTree tree(faces, F.positions());
  Points out = guarded_step(F, faces, tree, F.positions(), from, to, tree.pairs(F.positions()), rings, check_flips, rep);
  if (held_back) *held_back = rep.held_back;
  return out;
}

namespace {
// The vertices of F's own crossing pairs (`allowed`) and `rings` rings around them, as
// connected patches: patch_of[v] is v's patch or -1, patches[c] its vertices in order.
struct ContactPatches {
  std::vector<int> patch_of;
  std::vector<std::vector<int>> patches;
  ContactPatches(const TriMesh& mesh, const Triangles& faces, const std::vector<std::pair<int, int>>& allowed,
                 int rings)
      : patch_of(mesh.n_vertices(), -1) {
    const int n = static_cast<int>(mesh.n_vertices());
    std::vector<char> near(n, 0);
    std::vector<int> front;
    for (const auto& pr : allowed)
      for (int f : {pr.first, pr.second})
        for (int c = 0; c < 3; ++c)
          if (!near[faces(f, c)]) near[faces(f, c)] = 1, front.push_back(faces(f, c));
    for (int r = 0; r < rings; ++r) {
      std::vector<int> next;
      for (int v : front)
        for (auto nb : mesh.vv_range(mesh.vertex_handle(v)))
          if (!near[nb.idx()]) near[nb.idx()] = 1, next.push_back(nb.idx());
      front.swap(next);
    }
    for (int v = 0; v < n; ++v) {
      if (!near[v] || patch_of[v] >= 0) continue;
      const int id = static_cast<int>(patches.size());
      patches.emplace_back(1, v);
      patch_of[v] = id;
      for (size_t i = 0; i < patches[id].size(); ++i)
        for (auto nb : mesh.vv_range(mesh.vertex_handle(patches[id][i])))
          if (near[nb.idx()] && patch_of[nb.idx()] < 0) patch_of[nb.idx()] = id, patches[id].push_back(nb.idx());
      std::sort(patches[id].begin(), patches[id].end());
    }
  }
};

// untangle, with `tree` a broad phase on F's triangles (refitted here), `allowed` F's own
// crossing pairs, sorted, and `rings` rings around each crossing pair's corners moved with them.
Points untangle_with(const Mesh& F, const Triangles& faces, TriangleTree& tree, const Points& to, int max_rounds,
                     int* moved, int* crossing_left, const std::vector<std::pair<int, int>>& allowed, bool float32,
                     int rings) {
  const Points& P = F.positions();
  const int n = F.n_vertices(), nf = static_cast<int>(faces.rows());
  Points X = to;  // only the rows untangle moves change, so the rest stay exactly as given
  std::vector<std::pair<int, int>> crossing;  // pairs crossing in X and not in F
  for (const auto& pr : tree.pairs(X))
    if (!std::binary_search(allowed.begin(), allowed.end(), pr)) crossing.push_back(pr);
  std::vector<char> touched(n, 0);
  if (max_rounds > 0 && !crossing.empty()) {
    // Each round touches the corners of the crossing pairs, `rings` rings around them and the
    // triangles around those only.
    std::vector<int> vface_start(n + 1, 0), vface(3 * static_cast<size_t>(nf));
    for (int f = 0; f < nf; ++f)
      for (int c = 0; c < 3; ++c) ++vface_start[faces(f, c) + 1];
    for (int v = 0; v < n; ++v) vface_start[v + 1] += vface_start[v];
    {
      std::vector<int> fill(vface_start.begin(), vface_start.end() - 1);
      for (int f = 0; f < nf; ++f)
        for (int c = 0; c < 3; ++c) vface[fill[faces(f, c)]++] = f;
    }
    MovingTriangles moving(faces, X);
    Points sum = Points::Zero(n, 3);
    Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
    std::vector<char> changed_mark(nf, 0);
    std::vector<int> corners;  // the vertices of this round's crossing pairs, and `rings` rings around them
    std::vector<int> stamp(n, -1);  // round * (rings + 1) + the ring a vertex joined this round in
    const auto& mesh = F.openmesh();
    // Where F crosses itself (a closed mouth's corners), F's own triangles lie a hair apart, and
    // a pair that crosses there halves its way back for hundreds of rounds on a dense mesh (c04
    // at 148k vertices: 357 rounds, every pair left after 150 of them within 0.4 mm of F's own).
    // After kPatience rounds, a patch around such a contact with a crossing pair goes back to F's
    // own shape, moved as one by its mean offset: F's shape there crosses only where F does.
    constexpr int kPatience = 30;
    const ContactPatches contact(mesh, faces, allowed, rings + 1);
    const std::vector<int>& patch_of = contact.patch_of;
    const std::vector<std::vector<int>>& patches = contact.patches;
    std::vector<char> snap(patches.size(), 0);
    std::vector<int> snapped;  // this round's patches going back to F's shape
    for (int round = 0; round < max_rounds && !crossing.empty(); ++round) {
      // Each corner of a crossing pair goes halfway to the pair's mean offset from F (averaged
      // over the pairs it is in): the pair's relative offset halves, toward F's relative position,
      // which did not cross, while the pair as a whole keeps moving with the expression.
      corners.clear();
      for (const auto& pr : crossing) {
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        for (int f : {pr.first, pr.second})
          for (int c = 0; c < 3; ++c) mean += (X.row(faces(f, c)) - P.row(faces(f, c))) / 6.0;
        for (int f : {pr.first, pr.second})
          for (int c = 0; c < 3; ++c) {
            const int v = faces(f, c);
            if (count[v] == 0) corners.push_back(v), stamp[v] = round * (rings + 1);
            sum.row(v) += mean, count[v] += 1;
            if (round >= kPatience && patch_of[v] >= 0 && !snap[patch_of[v]])
              snap[patch_of[v]] = 1, snapped.push_back(patch_of[v]);
          }
      }
      // Ring r + 1 takes the mean offsets of its neighbours in ring r: on a dense mesh a crossing
      // is many triangles deep, and moving its corners alone dents it a triangle at a time.
      for (size_t r = 0, begin = 0; r < static_cast<size_t>(rings); ++r) {
        const size_t end = corners.size();
        const int ring = round * (rings + 1) + static_cast<int>(r) + 1;
        for (size_t i = begin; i < end; ++i) {
          const int v = corners[i];
          const Eigen::RowVector3d mean = sum.row(v) / count[v];
          for (auto nb : mesh.vv_range(mesh.vertex_handle(v))) {
            const int u = nb.idx();
            if (count[u] > 0 && stamp[u] != ring) continue;
            if (count[u] == 0) corners.push_back(u), stamp[u] = ring;
            sum.row(u) += mean, count[u] += 1;
          }
        }
        begin = end;
      }
      std::sort(corners.begin(), corners.end());  // the vertices in order, as a scan would visit them
      std::vector<int> changed;  // the triangles with a corner moved
      auto moved_to = [&](int v, const Eigen::RowVector3d& x) {
        X.row(v) = x;
        if (float32) X.row(v) = X.row(v).cast<float>().cast<double>();
        touched[v] = 1;
        for (int i = vface_start[v]; i < vface_start[v + 1]; ++i)
          if (!changed_mark[vface[i]]) changed_mark[vface[i]] = 1, changed.push_back(vface[i]);
      };
      std::sort(snapped.begin(), snapped.end());
      for (int c : snapped) {
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        for (int v : patches[c]) mean += X.row(v) - P.row(v);
        mean /= static_cast<double>(patches[c].size());
        for (int v : patches[c]) moved_to(v, P.row(v) + mean);
      }
      for (int v : corners) {
        if (patch_of[v] < 0 || !snap[patch_of[v]])
          moved_to(v, P.row(v) + 0.5 * (X.row(v) - P.row(v)) + 0.5 * sum.row(v) / count[v]);
        sum.row(v).setZero(), count[v] = 0;
      }
      for (int c : snapped) snap[c] = 0;
      snapped.clear();
      moving.move(X, changed);
      update_crossings(crossing, changed_mark, moving.pairs_involving(X, changed), allowed);
      for (int f : changed) changed_mark[f] = 0;
    }
  }
  if (moved) *moved = static_cast<int>(std::count(touched.begin(), touched.end(), 1));
  if (crossing_left) *crossing_left = static_cast<int>(crossing.size());
  return X;
}
}  // namespace

Points untangle(const Mesh& F, const Points& to, int max_rounds, int* moved, int* crossing_left,
                const std::vector<std::pair<int, int>>* given, bool float32, TriangleTree* tree) {
  const Triangles faces = F.faces();
  // One broad phase for F's test and X's, refitted to each (as the guard's is).
  std::unique_ptr<TriangleTree> own;
  if (!tree) own = std::make_unique<TriangleTree>(faces, F.positions()), tree = own.get();
  const std::vector<std::pair<int, int>> allowed = given ? *given : tree->pairs(F.positions());
  return untangle_with(F, faces, *tree, to, max_rounds, moved, crossing_left, allowed, float32, 0);
}

namespace {
void check_edge_unit(const std::string& unit) {
  if (unit != "face" && unit != "mesh") throw InputError("unknown edge unit '" + unit + "' (valid: face, mesh)");
}
}  // namespace

double unit_edge(const SchedulerOptions& o, const Mesh& F, const BasePoints& base) {
  check_edge_unit(o.edge_unit);
  if (o.edge_unit == "mesh") return F.mean_edge_length();
  // The ICT face model's mesh of 9.4k vertices: its 32 base points spread 13.0 of its mean edges.
  constexpr double kEdgesPerSpread = 13.0;
  const double e = base.ref_spread() / kEdgesPerSpread;
  if (!(e > 0)) throw InputError("--edge-unit face: the base points on F do not spread (give --edge-unit mesh)");
  return e;
}

double resolve_radius(const SchedulerOptions& o, const Mesh& F, const BasePoints& base) {
  return o.radius > 0 ? o.radius : o.radius_edges * unit_edge(o, F, base);
}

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
  const double D = resolve_radius(options_, F, base);
  const double edge_ratio = F.mean_edge_length() / unit_edge(options_, F, base);
  if (!(D > 0)) throw InputError("the search radius must be positive (got " + std::to_string(D) + ")");
  if (!(edge_ratio > 0) || !std::isfinite(edge_ratio))
    throw InputError("F's mean edge is " + std::to_string(F.mean_edge_length()) + ": the mesh has no extent");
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
      allowed_ = tree_->pairs(rest);
    };
    // (std::async's future waits in its destructor, so a throwing precompute waits for it too.)
    std::future<void> guard_part;
    tree_.reset(), allowed_.clear();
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
  const std::vector<std::pair<int, int>>& allowed = allowed_;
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
      next = guarded_step(R, faces, *tree_, rest, P, next, allowed, options_.guard_rings, true, rep);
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
        next = untangle_with(F, faces, *tree_, next, rounds, &rep.untangled, &left, allowed, false, rings);
        if (left > 0) next = guarded_step(R, faces, *tree_, rest, rest, next, allowed, options_.guard_rings, false, rep);
      } else {
        next = guarded_step(R, faces, *tree_, rest, P, next, allowed, options_.guard_rings, true, rep);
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
