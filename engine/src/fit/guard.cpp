// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This file: the guard and untangle.
#include "mimic/fit/guard.hpp"

#include <algorithm>
#include <memory>
#include <vector>

#include "fit/guard_detail.hpp"
#include "mimic/geometry/flips.hpp"

namespace mimic {

namespace {
// Brings `crossing`, the intersecting pairs of the shape last tested that are not F's own,
// up to date for X, where only the triangles in `changed` (marked in `changed_mark`)
// have a corner that moved: a pair's status can change only if one of its triangles moved.
// `found` are X's intersecting pairs involving `changed`.
void update_crossings(std::vector<std::pair<int, int>>& crossing, const std::vector<char>& changed_mark,
                      const std::vector<std::pair<int, int>>& found, const OwnCrossings& own) {
  crossing.erase(std::remove_if(crossing.begin(), crossing.end(),
                                [&](const auto& pr) { return changed_mark[pr.first] || changed_mark[pr.second]; }),
                 crossing.end());
  for (const auto& pr : found)
    if (!own.allows(pr)) crossing.push_back(pr);
}

// The vertices of F's own crossing pairs and `rings` rings around them, as
// connected patches: patch_of[v] is v's patch or -1, patches[c] its vertices in order.
struct ContactPatches {
  std::vector<int> patch_of;
  std::vector<std::vector<int>> patches;
  ContactPatches(const TriMesh& mesh, const Triangles& faces, const std::vector<std::pair<int, int>>& own, int rings)
      : patch_of(mesh.n_vertices(), -1) {
    const int n = static_cast<int>(mesh.n_vertices());
    std::vector<char> near(n, 0);
    std::vector<int> front;
    for (const auto& pr : own)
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

}  // namespace

namespace fit_detail {


// Moves from `prev` toward `next` as far as the surface stays clean: no intersecting pair of
// triangles that are not F's own (`own`) and no triangle flipped against the rest shape `rest`
// that `prev` had not flipped already (when `check_flips`). Returns the shape and counts the
// vertices held back.
Points guarded_step(const Mesh& mesh, const Triangles& faces, TriangleTree& tree, const Points& rest, const Points& prev,
                    const Points& next, const OwnCrossings& own, int rings,
                    bool check_flips, IterationReport& rep) {
  const int n = mesh.n_vertices(), nf = static_cast<int>(faces.rows());
  Eigen::VectorXd alpha = Eigen::VectorXd::Ones(n);
  const auto& m = mesh.openmesh();
  // The defects of X, the shape last tested, kept up to date from round to round rather than
  // searched for on the whole mesh: a triangle's flip, and a pair's crossing, can change only
  // where a vertex moved, and after the first round few do. The first round tests everything:
  // prev need not be clean, and on the faces every vertex moves anyway.
  Points X;
  std::vector<std::pair<int, int>> crossing;  // X's intersecting pairs that are not F's own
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
      update_crossings(crossing, changed_mark, tree.pairs(X), own);
    } else {
      if (!moving) moving = std::make_unique<MovingTriangles>(faces, X);  // on round 1's shape
      else moving->move(X, changed);
      update_crossings(crossing, changed_mark, moving->pairs_involving(X, changed), own);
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

// crossing pairs, sorted, and `rings` rings around each crossing pair's corners moved with them.
Points untangle_with(const Mesh& F, const Triangles& faces, TriangleTree& tree, const Points& to, int max_rounds,
                     int* moved, int* crossing_left, const OwnCrossings& own, bool float32,
                     int rings) {
  const Points& P = F.positions();
  const int n = F.n_vertices(), nf = static_cast<int>(faces.rows());
  Points X = to;  // only the rows untangle moves change, so the rest stay exactly as given
  std::vector<std::pair<int, int>> crossing;  // pairs crossing in X that are not F's own
  for (const auto& pr : tree.pairs(X))
    if (!own.allows(pr)) crossing.push_back(pr);
  std::vector<char> touched(n, 0);
  if (max_rounds > 0 && !crossing.empty()) {
    // Each round touches the corners of the crossing pairs, `rings` rings around them and the
    // triangles around those only.
    const VertexFaces around(faces, n);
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
    const ContactPatches contact(mesh, faces, own.pairs(), rings + 1);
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
        for (int i = around.start[v]; i < around.start[v + 1]; ++i)
          if (!changed_mark[around.face[i]]) changed_mark[around.face[i]] = 1, changed.push_back(around.face[i]);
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
      update_crossings(crossing, changed_mark, moving.pairs_involving(X, changed), own);
      for (int f : changed) changed_mark[f] = 0;
    }
  }
  if (moved) *moved = static_cast<int>(std::count(touched.begin(), touched.end(), 1));
  if (crossing_left) *crossing_left = static_cast<int>(crossing.size());
  return X;
}

}  // namespace fit_detail

using namespace fit_detail;

Points guard_toward(const Mesh& F, const Points& from, const Points& to, int rings, bool check_flips, int* held_back,
                    const OwnCrossings* given, TriangleTree* tree) {
  const Triangles faces = F.faces();
  IterationReport rep;
  std::unique_ptr<TriangleTree> own_tree;
  if (!tree) own_tree = std::make_unique<TriangleTree>(faces, F.positions()), tree = own_tree.get();
  const OwnCrossings found = given ? OwnCrossings() : OwnCrossings(faces, tree->pairs(F.positions()));
  Points out = guarded_step(F, faces, *tree, F.positions(), from, to, given ? *given : found, rings, check_flips, rep);
  if (held_back) *held_back = rep.held_back;
  return out;
}

Points untangle(const Mesh& F, const Points& to, int max_rounds, int* moved, int* crossing_left,
                const OwnCrossings* given, bool float32, TriangleTree* tree) {
  const Triangles faces = F.faces();
  // One broad phase for F's test and X's, refitted to each (as the guard's is).
  std::unique_ptr<TriangleTree> own_tree;
  if (!tree) own_tree = std::make_unique<TriangleTree>(faces, F.positions()), tree = own_tree.get();
  const OwnCrossings found = given ? OwnCrossings() : OwnCrossings(faces, tree->pairs(F.positions()));
  return untangle_with(F, faces, *tree, to, max_rounds, moved, crossing_left, given ? *given : found, float32, 0);
}

}  // namespace mimic
