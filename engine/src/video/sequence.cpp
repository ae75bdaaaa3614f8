// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This file: the sequence tracker.
#include "mimic/video/sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>

#include "mimic/depth/depth.hpp"
#include "mimic/core/error.hpp"
#include "mimic/fit/guard.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/fit/landmarks.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/eval/metrics.hpp"
#include "mimic/geometry/point_index.hpp"
#include "fit/report_json.hpp"

namespace mimic {

namespace fs = std::filesystem;

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

std::vector<double> low_pass_taps(double cutoff_hz, double fps) {
  if (!(cutoff_hz > 0) || !(fps > 0)) throw InputError("the temporal low-pass needs a positive cut-off and frame rate");
  const int m = static_cast<int>(std::ceil(0.8 * fps / cutoff_hz - 1e-9));
  std::vector<double> h(2 * m + 1);
  double sum = 0;
  for (int k = -m; k <= m; ++k) {
    const double x = 2.0 * cutoff_hz / fps * k;  // the sinc's argument, in half periods of the cut-off
    const double sinc = k == 0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x);
    const double hamming = m == 0 ? 1.0 : 0.54 + 0.46 * std::cos(M_PI * k / m);
    sum += h[m + k] = sinc * hamming;
  }
  for (double& v : h) v /= sum;
  return h;
}

// Each row of `P`'s height above `T`'s surface: the mean over T's points within `radius` (at
// most 16, the nearest) of the distance along their normals; 0 where none is that near. A
// mean, since the neutral view's depth noise would otherwise stay in every frame.
static std::vector<double> heights_above(const Points& P, const Target& T, double radius) {
  std::vector<double> h(P.rows(), 0.0);
  std::vector<int> ids;
  std::vector<double> d;
  for (int v = 0; v < P.rows(); ++v) {
    const Vec3 p = P.row(v).transpose();
    T.index().knn(p, 16, ids, d);
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < ids.size(); ++k)
      if (d[k] <= radius) sum += (p - T.points.row(ids[k]).transpose()).dot(T.normals.row(ids[k]).transpose()), ++n;
    if (n) h[v] = sum / n;
  }
  return h;
}

// Whether the frame `T` (aligned onto the neutral view) shows the face as `neutral` does around
// every row of `at` (F's frame; NaN rows skipped): within `radius` of it, the mean distance of
// T's points from `neutral` along its normals is within 10 standard errors of zero, plus `floor`
// for the pose's own error. A mouth that opens, a smile or a blink moves the surface under its
// base points by a millimetre or more; the mean over the ~70 points of a patch has the depth
// noise down to a fifth of that.
// - The noise is the median over the patches of their points' spread: a patch that moves
//   spreads too (an opening mouth's patch holds lip and gap), which would hide its own motion.
// - Both views are denoised, so their noise is correlated over the denoising window, and the
//   standard error as of independent points understates it: on the shared videos' rest frames
//   (noisy and detected base points) the worst patch reaches 0.8 of this bound, on their first
//   frames that move 1.0 to 1.8. (On the pixels as read, at 4 standard errors of each patch's
//   own spread and a fifth of a spacing, the test took s07's sneer, up to frame 29, for rest:
//   its base points were averaged into the rest, and every frame carried their motion.)
static bool at_rest(const Target& T, const Target& neutral, const Points& at, double radius, double floor) {
  std::vector<int> ids;
  std::vector<double> d;
  struct Patch {
    double mean, sd;
    int n;
  };
  std::vector<Patch> patches;
  for (int l = 0; l < at.rows(); ++l) {
    if (!at.row(l).allFinite()) continue;
    T.index().radius(at.row(l).transpose(), radius, ids, d);
    double sum = 0, sq = 0;
    int n = 0;
    for (int j : ids) {
      const Vec3 p = T.points.row(j).transpose();
      const int q = neutral.index().nearest(p, radius);
      if (q < 0) continue;
      const double h = (p - neutral.points.row(q).transpose()).dot(neutral.normals.row(q).transpose());
      sum += h, sq += h * h, ++n;
    }
    if (n < 10) continue;  // no depth there to tell
    const double mean = sum / n;
    patches.push_back({mean, std::sqrt(std::max(0.0, sq / n - mean * mean)), n});
  }
  if (patches.empty()) return true;
  std::vector<double> sd;
  for (const Patch& p : patches) sd.push_back(p.sd);
  std::nth_element(sd.begin(), sd.begin() + sd.size() / 2, sd.end());
  const double noise = sd[sd.size() / 2];
  return std::all_of(patches.begin(), patches.end(),
                     [&](const Patch& p) { return std::abs(p.mean) <= 10.0 * noise / std::sqrt(p.n) + floor; });
}

// A frame read and posed: its target in F's frame, and its base points as read.
struct SequenceTracker::Posed {
  Target T;
  BasePoints b;
  Similarity pose;  // camera -> F
};

struct SequenceTracker::Offsets {
  Points fit;    // the transferred fit's offsets from F
  Points slide;  // the flow's slide, low-passed over its node spacing (empty with the flow off)
};

struct SequenceTracker::State {
  Inputs neutral;  // F, the neutral view T0 and its base points, in F's frame
  Points R0, R1;   // the neutral fit; the last frame's fit
  Mesh rest;       // F at R0: the rest shape every frame's fit deforms
  // The neutral view as the surface frames are aligned onto, with normals re-estimated over
  // 40 neighbours: its pixel-grid normals carry the camera's noise, and point-to-plane ICP onto
  // noisy planes is biased. (R0 is smooth but covers only the face, which the expression moves:
  // aligning onto it measured worse once the expression starts.)
  Target surface;
  OwnCrossings own;  // where F crosses itself
  Triangles faces;                            // F's
  std::unique_ptr<TriangleTree> tree;         // a broad phase on F's triangles, for every frame's untangle
  std::unique_ptr<Scheduler> frame_fit;
  std::unique_ptr<Transfer> transfer;
  std::unique_ptr<Detector> detector;  // where base points are detected
  PixelBox last_face;                  // the face the detector found last
  PointIndex head;  // F's vertices: which target points are on or near the head
  double reach = 0;
  Similarity pose;  // camera -> F, the last frame's
  bool tracking = false;
  int next = 0;                   // the frame track() expects
  int fitted = 0;                 // frames fitted so far
  Points last_seen;               // each base point where last seen, F's frame (NaN: not yet)
  // Per base point, R0's vertex minus the base point at rest (rest_base_points): a frame's
  // base point moves its vertex by its own motion since the rest, not by that plus the one
  // neutral frame's noise, which would otherwise come back in every frame as expression.
  Points base_shift;
  std::vector<int> rest_frames;   // the frames around the neutral one found at rest
  std::map<int, Similarity> rest_pose;  // their poses, found once, and the neutral frame's
  std::vector<double> taps;       // the low-pass over time, 2m + 1
  std::vector<double> flow_taps;  // the flow's, at its own cut-off (empty with the flow off)
  // The fitted frames the low-passes still need (from frame `first` on): each one's result as
  // offsets from F, before the guard, and its report.
  std::deque<Offsets> offsets;
  std::deque<FrameReport> reports;
  int first = 0;
  BasePoints ref_side;            // F's base points, with no target side
  Points P0;                      // F's positions
  std::vector<double> heights;    // per vertex of R0, its height above the neutral view
  SkinSlide slide;                // the skin's motion along itself, B's neutral view to a frame
  Points last_out;                // the last frame track() returned: no crossing F does not have
  // The frames' mean offset from F over B's rest (rest_offset): empty until it is known.
  Points rest_offset;
  double ms_neutral = 0;
  NeutralCost neutral_cost;
};

SequenceTracker::~SequenceTracker() = default;
const Mesh& SequenceTracker::reference() const { return s_->neutral.F; }
const Inputs& SequenceTracker::neutral() const { return s_->neutral; }
const Points& SequenceTracker::neutral_fit() const { return s_->R0; }
double SequenceTracker::ms_neutral() const { return s_->ms_neutral; }
const SequenceTracker::NeutralCost& SequenceTracker::ms_neutral_parts() const { return s_->neutral_cost; }
int SequenceTracker::flow_nodes() const { return s_->slide.nodes(); }

SequenceTracker::SequenceTracker(const Registry& registry, SequenceOptions options)
    : opt_(std::move(options)), s_(std::make_unique<State>()) {
  const auto t0 = Clock::now();
  const int n = frames();
  if (n == 0) throw InputError("the sequence has no frames");
  if (!opt_.images.empty() && static_cast<int>(opt_.images.size()) != n)
    throw InputError("the sequence has " + std::to_string(n) + " depth frames but " + std::to_string(opt_.images.size()) +
                     " images; they are matched by order");
  if (!opt_.detects() && static_cast<int>(opt_.base_frames.size()) != n)
    throw InputError("the sequence has " + std::to_string(n) + " depth frames but " +
                     std::to_string(opt_.base_frames.size()) + " base-point files; they are matched by order");
  if (!(opt_.fps > 0)) throw InputError("--fps must be positive");
  if (opt_.iterations < 1) throw InputError("--frame-iterations must be at least 1");
  if (!(opt_.rest_seconds >= 0)) throw InputError("--rest-seconds must be 0 or more");
  JobOptions nj = opt_.job;
  if (nj.has_neutral()) {
    nj = nj.neutral_view();
  } else {
    if (opt_.neutral_frame < 0 || opt_.neutral_frame >= n)
      throw InputError("--neutral-frame " + std::to_string(opt_.neutral_frame) + " is outside the sequence's frames 0.." +
                       std::to_string(n - 1));
    nj.target = opt_.frames[opt_.neutral_frame];
    nj.base_target = opt_.detects() ? "detect" : opt_.base_frames[opt_.neutral_frame];
    if (!opt_.images.empty()) nj.image = opt_.images[opt_.neutral_frame];
  }
  // Build the strategies before the files are read: a bad name fails first.
  SchedulerOptions sched = opt_.job.schedule;
  sched.guard = false;  // the fits measure B; the guard watches the transferred result instead
  Scheduler neutral_fit(make_pipeline(registry, opt_.job.neutral_pipeline()), sched);
  sched.iterations = opt_.iterations;
  sched.rms_last = false;  // reporting only, and sequence.json does not report it
  s_->frame_fit = std::make_unique<Scheduler>(make_pipeline(registry, opt_.job.pipeline), sched);
  s_->transfer = registry.transfer.create(opt_.job.transfer);
  if (opt_.detects() || nj.detects()) s_->detector = registry.detector.create(opt_.job.detector);

  State& s = *s_;
  const bool smooth = nj.depth.smooth > 0 && extension(nj.target) == ".png";
  JobOptions raw = nj;  // aligned on the pixels as read
  raw.depth.smooth = 0;
  std::unique_ptr<Detector> mesh_detector;  // F's base points, where no file gives them
  if (opt_.job.detects_reference()) mesh_detector = registry.detector.create(StrategySpec::parse(kMeshLandmarksDetector));
  s.neutral = load_inputs(raw, nullptr, s.detector.get(), mesh_detector.get());
  if (s.neutral.detection) s.last_face = s.neutral.detection->face;
  if (smooth) {
    // The neutral view denoised as every frame is, in the same place.
    Target T = depth_to_target(read_depth_png(nj.target), read_camera(nj.camera), nj.depth, nj.target);
    const Similarity& S = s.neutral.alignment.transform;
    if (nj.align != "none") T.transform(S.scale, S.rotation, S.translation);
    s.neutral.T = std::move(T);
  }
  NeutralCost& cost = s.neutral_cost;
  cost.base_ref = s.neutral.ms_reference_base;
  cost.detect = s.neutral.detection ? s.neutral.detection->ms : 0.0;
  cost.load = ms_since(t0) - cost.base_ref - cost.detect;
  auto t1 = Clock::now();
  const Mesh& F = s.neutral.F;
  s.R0 = neutral_fit.run(F, s.neutral.T, s.neutral.base).positions;
  cost.fit = ms_since(t1);
  t1 = Clock::now();
  s.R1 = s.R0;
  s.rest = F.at_rest(s.R0);
  const FitLengths lengths = fit_lengths(sched, F, s.neutral.base);  // R0's fit, on F
  s.heights = heights_above(s.R0, s.neutral.T, lengths.radius);
  s.surface = neutral_surface(s.neutral);
  s.transfer->precompute(F);
  s.slide = skin_slide(opt_.job, lengths, s.neutral, s.R0, &s.surface);
  if (!s.slide.empty()) s.flow_taps = low_pass_taps(opt_.flow_cutoff, opt_.fps);
  const Points& P = s.P0 = F.positions();
  s.faces = F.faces();
  s.tree = std::make_unique<TriangleTree>(s.faces, P);
  s.own = OwnCrossings(s.faces, s.tree->pairs(P));
  s.head = PointIndex(P);
  s.reach = 0.1 * (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
  s.pose = s.neutral.alignment.transform;
  // The neutral frame's pose onto the neutral view is the neutral's own alignment, exactly.
  if (!opt_.job.has_neutral()) s.rest_pose[opt_.neutral_frame] = s.pose;
  s.ref_side = s.neutral.base;
  s.ref_side.target.setConstant(std::numeric_limits<double>::quiet_NaN());
  s.last_seen = Points::Constant(s.ref_side.size(), 3, std::numeric_limits<double>::quiet_NaN());
  s.taps = low_pass_taps(opt_.cutoff, opt_.fps);
  s.last_out = P;
  s.base_shift = Points::Zero(s.ref_side.size(), 3);
  cost.precompute = ms_since(t1);
  t1 = Clock::now();
  rest_base_points();
  cost.rest = ms_since(t1);
  s.ms_neutral = ms_since(t0);
}

// The neutral view's base points are one frame's, and a detector's error in one frame (3 mm
// and more) would be in every frame's motion. A performer who starts at rest stays so for a
// while: the frames next to the neutral one that show the same face (at_rest) see the same base
// points with fresh noise, so their mean in F's frame is the better rest. Up to rest_seconds
// either side, until the first frame that moves. Not for a separate neutral image.
void SequenceTracker::rest_base_points() {
  State& s = *s_;
  const BasePoints& nb = s.neutral.base;
  if (opt_.job.has_neutral()) return;
  const double spacing = s.surface.spacing();
  Points sum = Points::Zero(nb.size(), 3);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(nb.size());
  auto add = [&](const BasePoints& b, const Similarity& pose) {
    for (int l = 0; l < b.size(); ++l)
      if (b.usable(l) && nb.usable(l)) sum.row(l) += pose.apply(b.target.row(l).transpose()).transpose(), ++count[l];
  };
  add(nb, Similarity{});
  const int n0 = opt_.neutral_frame, n = frames(), reach = static_cast<int>(std::lround(opt_.rest_seconds * opt_.fps));
  for (int dir : {1, -1}) {
    if (s.neutral.detection) s.last_face = s.neutral.detection->face;  // each way from the neutral's face
    for (int j = n0 + dir; j >= 0 && j < n && std::abs(j - n0) <= reach; j += dir) {
      FrameReport r;
      const Posed f = pose_frame(j, opt_.icp, r);
      if (!at_rest(f.T, s.surface, nb.target, 4 * spacing, 0.5 * spacing)) break;
      add(f.b, f.pose);
      s.rest_frames.push_back(j);
      s.rest_pose[j] = f.pose;
    }
  }
  std::sort(s.rest_frames.begin(), s.rest_frames.end());
  for (int l = 0; l < nb.size(); ++l)
    if (count[l] > 0 && nb.ref_vertex[l] >= 0) s.base_shift.row(l) = s.R0.row(nb.ref_vertex[l]) - sum.row(l) / count[l];
}

const std::vector<int>& SequenceTracker::rest_frames() const { return s_->rest_frames; }

int SequenceTracker::rest_end() const {
  return s_->rest_frames.empty() ? 0 : std::max(s_->rest_frames.back(), opt_.neutral_frame);
}

// Where the frames' fit and slide put A while B rests: their mean offset from F over the
// neutral frame and the rest frames (zero with a separate neutral image, which has no rest
// frames). It is not zero: the frames' fit is not the neutral fit (a few iterations a frame,
// warm-started, held where the base points put it), and on the shared videos it settles 0.3 to
// 0.45 mm from R0, much the same before and after the performance (it is not the fit of the
// neutral view: run to convergence on that, the frames' fit stays within 0.12 mm of R0). Every
// frame's motion is taken from it, so that A rests where B does: the truth's rest frames 0.31 /
// 0.43 / 0.40 -> 0.13-0.15 / 0.09-0.17 / 0.12-0.30 mm from F (s01 / s06 / s07, noisy base
// points), and the expressions lose it too (ratio 0.466 / 0.493 / 0.461 -> 0.456 / 0.494 /
// 0.454, with the rest test above). s07's rest frames then need no untangling: 6-7 -> 9.5-10
// frames/s. With detected base points it helps s06 and s07 a little and costs s01 0.02.
Points SequenceTracker::rest_offset() const {
  const State& s = *s_;
  Points sum = Points::Zero(s.P0.rows(), 3);
  if (opt_.job.has_neutral()) return sum;
  std::vector<int> frames = s.rest_frames;
  frames.push_back(opt_.neutral_frame);
  for (int j : frames) {
    const Offsets& o = s.offsets[j - s.first];
    sum += o.fit;
    if (o.slide.size()) sum += o.slide;
  }
  return sum / static_cast<double>(frames.size());
}

int SequenceTracker::look_ahead() const { return static_cast<int>(std::max(s_->taps.size(), s_->flow_taps.size()) / 2); }

Points SequenceTracker::track(int i, FrameReport& r) {
  State& s = *s_;
  if (i != s.next) throw std::logic_error("SequenceTracker::track: frames must come in order");
  ++s.next;
  const int M = look_ahead(), n = frames();
  // The rest's frames are fitted before the first frame is given, for rest_offset.
  const int until = s.rest_offset.size() ? i + M : std::max(i + M, rest_end());
  while (s.fitted < n && s.fitted <= until) {
    s.reports.emplace_back();
    s.offsets.push_back(fit_frame(s.fitted, s.reports.back()));
    ++s.fitted;
  }
  const Mesh& F = s.neutral.F;
  const auto t0 = Clock::now();
  if (s.rest_offset.size() == 0) s.rest_offset = rest_offset();
  // Past the first and the last frame, the low-passes see them repeated.
  Points out = s.P0 - s.rest_offset;
  const auto at = [&](int k) -> const Offsets& { return s.offsets[std::clamp(i + k, 0, n - 1) - s.first]; };
  const int m = static_cast<int>(s.taps.size() / 2), mf = static_cast<int>(s.flow_taps.size() / 2);
  for (int k = -m; k <= m; ++k) out += s.taps[m + k] * at(k).fit;
  for (int k = -mf; k <= mf && !s.flow_taps.empty(); ++k) out += s.flow_taps[mf + k] * at(k).slide;
  r = s.reports[i - s.first];
  while (s.first < i + 1 - M) s.offsets.pop_front(), s.reports.pop_front(), ++s.first;
  // After the low-pass, and on the values A.glb gives back, so that what the guard lets
  // through is what is read: A.glb stores float32 F and, per frame, the float32 offset
  // float(x) - float(F), which a reader adds back. The offset is exact only where the two lie
  // within a factor 2 of each other (Sterbenz); where a coordinate is near 0 (the face's
  // midline, where the lips meet) it is rounded once more, by up to a nanometre, which can
  // close a gap untangle left between touching parts.
  const Points P0f = s.P0.cast<float>().cast<double>();
  const auto stored = [&](const Points& x) -> Points {
    Points y(x.rows(), 3);
    for (int v = 0; v < x.rows(); ++v)
      for (int c = 0; c < 3; ++c)
        y(v, c) = P0f(v, c) + static_cast<double>(static_cast<float>(x(v, c)) - static_cast<float>(s.P0(v, c)));
    return y;
  };
  // The crossings F does not have among the triangles of the rows where `y` differs from `x`
  // (self_intersecting_pairs_involving, the bench's own test).
  const auto new_crossings = [&](const Points& x, const Points& y) {
    std::vector<int> tris;
    const Triangles& T = s.faces;
    for (int f = 0; f < T.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        if (x.row(T(f, c)) != y.row(T(f, c))) {
          tris.push_back(f);
          break;
        }
    if (tris.empty()) return 0;
    int n = 0;
    for (const auto& pr : self_intersecting_pairs_involving(T, y, tris))
      n += !s.own.allows(pr);
    return n;
  };
  out = stored(out);
  bool clean = !opt_.job.schedule.guard;
  for (int pass = 0; pass < 3 && !clean; ++pass) {
    int moved = 0, left = 0, held = 0;
    Points x = untangle(F, out, 100, &moved, &left, &s.own, true, s.tree.get());
    r.untangled += moved;
    if (left == 0) {
      // Checked once more where anything changed: untangle rounds what it moves to float32,
      // not as A.glb gives it back, and its count of what is left, kept up round by round,
      // has missed a crossing (frame 295 of the 900-frame run with noisy base points).
      Points y = stored(x);
      if (new_crossings(out, y) == 0) {
        out = std::move(y);
        clean = true;
        break;
      }
      x = std::move(y);
    }
    out = stored(guard_toward(F, s.P0, x, 0, false, &held, &s.own, s.tree.get()));
    r.held_back += held;
  }
  if (!clean) {
    // Three passes left a crossing (guard_toward's step is free of them in double precision;
    // the float32 values may not be): count what is left, and if any, step from the last
    // frame's result, which had none, as far toward this one as stays free of them.
    int left = 0, held = 0;
    untangle(F, out, 0, nullptr, &left, &s.own, true, s.tree.get());
    if (left > 0) {
      out = stored(guard_toward(F, s.last_out, out, 0, false, &held, &s.own, s.tree.get()));
      untangle(F, out, 0, nullptr, &left, &s.own, true, s.tree.get());
      if (left > 0) out = s.last_out, held = F.n_vertices();
      r.held_back += held;
    }
  }
  s.last_out = out;
  r.ms_transfer += ms_since(t0);
  return out;
}

SequenceTracker::Posed SequenceTracker::pose_frame(int i, int icp_rounds, FrameReport& r) {
  State& s = *s_;
  auto t0 = Clock::now();
  JobOptions v = opt_.job;
  v.target = opt_.frames[i];
  v.base_target = opt_.detects() ? "detect" : opt_.base_frames[i];
  if (!opt_.images.empty()) v.image = opt_.images[i];
  Posed f;
  f.b = s.ref_side;
  if (opt_.detects()) {
    BaseDetection d;
    d.face = s.last_face;  // the detector looks there first
    d.missing_ok = true;
    read_view(v, f.T, f.b, s.detector.get(), &d);
    if (d.found) s.last_face = d.face;
    r.detected = d.found;
    r.ms_detect = d.ms;
    if (!opt_.job.has_neutral() && i == opt_.neutral_frame) {
      // The neutral frame is the neutral view: its base points are the neutral's, found once
      // with a still's care, and the next frame's face is looked for where they were. Tracked
      // anew after the rest frames (rest_base_points) had moved the face on, s01's came out 2
      // to 10 cm off, its pose 40 cm, and its first five frames' fits 14-20 mm.
      const Similarity back = s.neutral.alignment.transform.inverse();
      f.b.target.setConstant(std::numeric_limits<double>::quiet_NaN());
      for (int l = 0; l < f.b.size(); ++l)
        if (s.neutral.base.usable(l)) f.b.target.row(l) = back.apply(s.neutral.base.target.row(l).transpose()).transpose();
      if (s.neutral.detection) s.last_face = s.neutral.detection->face;
    }
  } else {
    read_view(v, f.T, f.b);
  }
  if (f.b.target.rows() != f.b.size())
    input_error(v.base_target, "holds " + std::to_string(f.b.target.rows()) + " base points, but " +
                                   opt_.job.base_reference + " has " + std::to_string(f.b.size()));
  r.target_points = f.T.size();
  r.ms_load = ms_since(t0);

  t0 = Clock::now();
  const BasePoints& b = f.b;
  const Target& T = f.T;
  // Base points both views have, chosen as for a still (the nose and the eye corners).
  BasePoints both = b;
  for (int l = 0; l < both.size(); ++l)
    if (!s.neutral.base.usable(l)) both.target.row(l).setConstant(std::numeric_limits<double>::quiet_NaN());
  bool robust = false;
  const std::vector<int> ids = alignment_base_ids(both, opt_.job.align_points, robust);
  auto from_base_points = [&]() {
    Points src(ids.size(), 3), dst(ids.size(), 3);
    for (size_t k = 0; k < ids.size(); ++k) src.row(k) = b.target.row(ids[k]), dst.row(k) = s.neutral.base.target.row(ids[k]);
    return align_base_points(src, dst, "rigid", 3.0, robust).transform;
  };
  // ICP onto the neutral view of a few thousand points spread over the frame, those on or near
  // the head (a static background would hold the head where the camera is). Six parameters
  // need no more, and each round costs a nearest-point query per point.
  auto refine = [&](const Similarity& start, int rounds) {
    const int every = std::max(1, T.size() / 4000);
    std::vector<Vec3> near;
    for (int j = 0; j < T.size(); j += every) {
      const Vec3 x = start.apply(T.points.row(j).transpose());
      if (s.head.nearest(x, s.reach) >= 0) near.push_back(x);
    }
    Points X(near.size(), 3);
    for (size_t k = 0; k < near.size(); ++k) X.row(k) = near[k].transpose();
    return compose(start, icp_point_to_plane(X, s.surface, rounds));
  };
  const bool have_base = ids.size() >= 3;
  // From the base points, not from the last pose: trimmed ICP settles near where it starts, so
  // a chain of frames each started from the last drifts behind a moving head (measured against
  // B's true poses: 0.5-1 mm more per frame). The base points carry no such memory, and the
  // low-pass on the result smooths their noise. The first frame gets the neutral's ICP rounds.
  const auto known = s.rest_pose.find(i);
  f.pose = known != s.rest_pose.end() ? known->second : refine(have_base ? from_base_points() : s.pose, icp_rounds);
  f.T.transform(f.pose.scale, f.pose.rotation, f.pose.translation);
  r.alignment.method = "rigid onto the neutral view: base points, then point-to-plane ICP";
  r.alignment.transform = f.pose;
  r.alignment.pairs = static_cast<int>(ids.size());
  r.alignment.rms_after = have_base ? residual_rms(f.pose, b.target(ids, Eigen::all), s.neutral.base.target(ids, Eigen::all)) : 0.0;
  r.ms_align = ms_since(t0);
  return f;
}

SequenceTracker::Offsets SequenceTracker::fit_frame(int i, FrameReport& r) {
  State& s = *s_;
  const Mesh& F = s.neutral.F;
  r = FrameReport{};
  r.index = i;
  r.depth = opt_.frames[i];
  r.base_points = opt_.detects() ? "detected" : opt_.base_frames[i];
  Posed f = pose_frame(i, s.tracking ? opt_.icp : std::max(opt_.icp, opt_.job.neutral_icp), r);
  s.pose = f.pose;
  s.tracking = true;
  const BasePoints& b = f.b;
  const Target& T = f.T;
  const Similarity& pose = f.pose;
  auto t0 = Clock::now();

  // ---- base points in F's frame; a missing one holds where it was last seen ----
  BasePoints bf = b;
  for (int l = 0; l < b.size(); ++l) {
    if (b.ref_vertex[l] < 0) continue;  // a fixed anchor constrains nothing
    if (b.usable(l)) {
      s.last_seen.row(l) = pose.apply(b.target.row(l).transpose()).transpose() + s.base_shift.row(l);
      r.base_used.push_back(l);
    } else {
      if (!s.last_seen.row(l).allFinite()) s.last_seen.row(l) = s.R1.row(b.ref_vertex[l]);
      r.base_missing.push_back(l);
    }
    bf.target.row(l) = s.last_seen.row(l);
  }
  r.ms_align += ms_since(t0);

  // ---- the fit, from the last frame's, deforming R0 ----
  t0 = Clock::now();
  const TransferResult fit = s.frame_fit->run(s.rest, T, bf, nullptr, &s.R1, &s.heights);
  s.R1 = fit.positions;
  if (!fit.iterations.empty()) r.pairs_found = fit.iterations.back().pairs_found, r.pairs_kept = fit.iterations.back().pairs_kept;
  r.ms_fit = ms_since(t0);

  // ---- R0 -> R1 onto F, R1 slid along the skin as the depth shows B's neutral surface moved ----
  t0 = Clock::now();
  // The slide is an offset on R0's vertices, added to F as it is (as displacement adds R1 - R0).
  Offsets out;
  out.fit = s.transfer->apply(F, s.R0, s.R1);
  if (!out.fit.allFinite()) throw std::runtime_error("transfer '" + opt_.job.transfer.name + "' produced non-finite positions");
  out.fit -= s.P0;
  if (!s.slide.empty()) out.slide = s.slide.offsets(s.R1, T);
  r.ms_transfer = ms_since(t0);
  return out;
}

}  // namespace mimic
