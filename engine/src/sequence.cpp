#include "mimic/sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mimic/error.hpp"
#include "mimic/metrics.hpp"
#include "mimic/point_index.hpp"
#include "report_json.hpp"

namespace mimic {

namespace fs = std::filesystem;

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The frames a printf pattern names: the numbers its folder holds, lowest to highest, all of them.
std::vector<std::string> pattern_frames(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) input_error(pattern, "its folder " + dir.string() + " does not exist");
  auto name = [&](long k) {
    std::vector<char> buf(pattern.size() + 32);
    std::snprintf(buf.data(), buf.size(), pattern.c_str(), static_cast<int>(k));
    return std::string(buf.data());
  };
  // Which numbers exist: parse each file name in the folder against the pattern's name part.
  const std::string leaf = p.filename().string();
  const auto pct = leaf.find('%');
  const auto conv = leaf.find('d', pct);
  if (pct == std::string::npos || conv == std::string::npos || leaf.find('%', pct + 1) != std::string::npos)
    input_error(pattern, "a frame pattern needs exactly one %d (like frame_%04d.png) in its file name");
  const std::string head = leaf.substr(0, pct), tail = leaf.substr(conv + 1);
  long lo = -1, hi = -1;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.size() <= head.size() + tail.size() || f.compare(0, head.size(), head) != 0 ||
        f.compare(f.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string digits = f.substr(head.size(), f.size() - head.size() - tail.size());
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    const long k = std::stol(digits);
    if (fs::path(name(k)).filename() != f) continue;  // another width of number
    lo = lo < 0 ? k : std::min(lo, k), hi = std::max(hi, k);
  }
  if (lo < 0) input_error(pattern, "no file matches this frame pattern");
  std::vector<std::string> out;
  for (long k = lo; k <= hi; ++k) {
    out.push_back(name(k));
    if (!fs::exists(out.back()))
      input_error(out.back(), "frame " + std::to_string(k) + " is missing (the pattern's frames run " +
                                  std::to_string(lo) + ".." + std::to_string(hi) + ")");
  }
  return out;
}
}  // namespace

std::vector<std::string> list_frames(const std::string& spec, const std::string& ext) {
  std::vector<std::string> out;
  if (spec.find('%') != std::string::npos) {
    out = pattern_frames(spec);
  } else if (fs::is_directory(spec)) {
    for (const auto& e : fs::directory_iterator(spec))
      if (e.is_regular_file() && extension(e.path().string()) == ext) out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    if (out.empty()) input_error(spec, "the folder holds no " + ext + " files");
  } else {
    std::ifstream in(spec);
    if (!in) input_error(spec, "cannot open (not a frame pattern with %d, a folder, or a list file)");
    const fs::path dir = fs::path(spec).parent_path();
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      line = line.substr(0, line.find('#'));
      line.erase(0, line.find_first_not_of(" \t\r"));
      line.erase(line.find_last_not_of(" \t\r") + 1);
      if (line.empty()) continue;
      const fs::path f = fs::path(line).is_absolute() ? fs::path(line) : dir / line;
      if (!fs::exists(f)) input_error(f.string(), "missing (line " + std::to_string(n) + " of " + spec + ")");
      out.push_back(f.string());
    }
    if (out.empty()) input_error(spec, "the list names no frames");
  }
  return out;
}

Vec3 OneEuro::operator()(const Vec3& raw, double dt) {
  auto alpha = [dt](double cutoff) {
    const double tau = 1.0 / (2.0 * M_PI * cutoff);
    return 1.0 / (1.0 + tau / dt);
  };
  if (!started) {
    started = true;
    x = raw;
    dx.setZero();
    return x;
  }
  const Vec3 speed = (raw - x) / dt;
  dx += alpha(d_cutoff) * (speed - dx);
  x += alpha(min_cutoff + beta * dx.norm()) * (raw - x);
  return x;
}

struct SequenceTracker::State {
  Inputs neutral;  // F, the neutral view T0 and its base points, in F's frame
  Points R0, R1;   // the neutral fit; the last frame's fit
  Mesh rest;       // F at R0: the rest shape every frame's fit deforms
  // The neutral view as the surface frames are aligned onto, with normals re-estimated over
  // 40 neighbours: its pixel-grid normals carry the camera's noise, and point-to-plane ICP onto
  // noisy planes is biased. (R0 is smooth but covers only the face, which the expression moves:
  // aligning onto it measured worse once the expression starts.)
  Target surface;
  std::vector<std::pair<int, int>> allowed;  // F's own intersecting triangle pairs
  std::unique_ptr<Scheduler> frame_fit;
  std::unique_ptr<Transfer> transfer;
  PointIndex head;  // F's vertices: which target points are on or near the head
  double reach = 0, edge = 0;
  Similarity pose;  // camera -> F, the last frame's
  bool tracking = false;
  int next = 0;                   // the frame track() expects
  std::vector<OneEuro> filter;    // per base point, in F's frame
  // The head pose is filtered through where it puts a few head-fixed points in the camera:
  // F's centre and one point out along each axis, each point filtered on its own, the pose
  // fitted back to them. (A head moves smoothly; fresh depth noise makes each frame's ICP
  // pose shake by about half a millimetre, which would shake the whole face.)
  Points anchors;
  std::vector<OneEuro> pose_filter;
  std::vector<OneEuro> out_filter;  // per vertex of the result, on its offset from F
  std::vector<double> unseen;     // seconds since each base point was last seen
  BasePoints ref_side;            // F's base points, with no target side
  Points P0;                      // F's positions
  double ms_neutral = 0;
};

SequenceTracker::~SequenceTracker() = default;
const Mesh& SequenceTracker::reference() const { return s_->neutral.F; }
const Inputs& SequenceTracker::neutral() const { return s_->neutral; }
const Points& SequenceTracker::neutral_fit() const { return s_->R0; }
double SequenceTracker::ms_neutral() const { return s_->ms_neutral; }

SequenceTracker::SequenceTracker(const Registry& registry, SequenceOptions options)
    : opt_(std::move(options)), s_(std::make_unique<State>()) {
  const auto t0 = Clock::now();
  const int n = frames();
  if (n == 0) throw InputError("the sequence has no frames");
  if (static_cast<int>(opt_.base_frames.size()) != n)
    throw InputError("the sequence has " + std::to_string(n) + " depth frames but " +
                     std::to_string(opt_.base_frames.size()) + " base-point files; they are matched by order");
  if (!(opt_.fps > 0)) throw InputError("--fps must be positive");
  if (opt_.iterations < 1) throw InputError("--frame-iterations must be at least 1");
  JobOptions nj = opt_.job;
  if (nj.has_neutral()) {
    nj = nj.neutral_view();
  } else {
    if (opt_.neutral_frame < 0 || opt_.neutral_frame >= n)
      throw InputError("--neutral-frame " + std::to_string(opt_.neutral_frame) + " is outside the sequence's frames 0.." +
                       std::to_string(n - 1));
    nj.target = opt_.frames[opt_.neutral_frame];
    nj.base_target = opt_.base_frames[opt_.neutral_frame];
  }
  // Build the strategies before the files are read: a bad name fails first.
  SchedulerOptions sched = opt_.job.schedule;
  sched.guard = false;  // the fits measure B; the guard watches the transferred result instead
  Scheduler neutral_fit(make_pipeline(registry, opt_.job.pipeline), sched);
  sched.iterations = opt_.iterations;
  sched.rms_last = false;  // reporting only, and sequence.json does not report it
  s_->frame_fit = std::make_unique<Scheduler>(make_pipeline(registry, opt_.job.pipeline), sched);
  s_->transfer = registry.transfer.create(opt_.job.transfer);

  State& s = *s_;
  s.neutral = load_inputs(nj);
  const Mesh& F = s.neutral.F;
  s.R0 = neutral_fit.run(F, s.neutral.T, s.neutral.base).positions;
  s.R1 = s.R0;
  s.rest = F.at_rest(s.R0);
  s.surface.points = s.neutral.T.points;
  s.surface.on_border = s.neutral.T.on_border;
  s.surface.estimate_normals(40, s.neutral.alignment.transform.translation);  // toward the camera
  s.transfer->precompute(F);
  const Points& P = s.P0 = F.positions();
  s.allowed = self_intersecting_pairs(F.faces(), P);
  s.head = PointIndex(P);
  s.reach = 0.1 * (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
  s.edge = F.mean_edge_length();
  s.pose = s.neutral.alignment.transform;
  s.ref_side = s.neutral.base;
  s.ref_side.target.setConstant(std::numeric_limits<double>::quiet_NaN());
  // One setting for every temporal filter: the pose's, the base points' and the result's.
  const auto filters = [&](size_t n) {
    OneEuro f;
    f.min_cutoff = opt_.min_cutoff, f.beta = opt_.beta / s.edge;
    return std::vector<OneEuro>(n, f);
  };
  s.filter = filters(s.ref_side.size());
  s.unseen.assign(s.ref_side.size(), 0.0);
  const Vec3 lo = P.colwise().minCoeff().transpose(), hi = P.colwise().maxCoeff().transpose();
  s.anchors.resize(4, 3);
  for (int k = 0; k < 4; ++k) {
    Vec3 a = 0.5 * (lo + hi);
    if (k > 0) a[k - 1] += 0.5 * (hi - lo)[k - 1];
    s.anchors.row(k) = a.transpose();
  }
  s.out_filter = filters(F.n_vertices());
  s.pose_filter = filters(4);
  s.ms_neutral = ms_since(t0);
}

Points SequenceTracker::track(int i, FrameReport& r) {
  State& s = *s_;
  if (i != s.next) throw std::logic_error("SequenceTracker::track: frames must come in order");
  ++s.next;
  const Mesh& F = s.neutral.F;
  const double dt = 1.0 / opt_.fps;
  r = FrameReport{};
  r.index = i;
  r.depth = opt_.frames[i];
  r.base_points = opt_.base_frames[i];

  auto t0 = Clock::now();
  JobOptions v = opt_.job;
  v.target = r.depth;
  v.base_target = r.base_points;
  Target T;
  BasePoints b = s.ref_side;
  read_view(v, T, b);
  if (b.target.rows() != b.size())
    input_error(r.base_points, "holds " + std::to_string(b.target.rows()) + " base points, but " +
                                   opt_.job.base_reference + " has " + std::to_string(b.size()));
  r.target_points = T.size();
  r.ms_load = ms_since(t0);

  // ---- head pose: camera -> F, through the neutral view ----
  t0 = Clock::now();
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
  // filter below smooths their noise. The first frame gets the neutral's ICP rounds.
  Similarity pose = refine(have_base ? from_base_points() : s.pose,
                           s.tracking ? opt_.icp : std::max(opt_.icp, opt_.job.neutral_icp));
  {
    const Similarity to_camera = pose.inverse();
    Points seen(4, 3);
    for (int k = 0; k < 4; ++k)
      seen.row(k) = s.pose_filter[k](to_camera.apply(s.anchors.row(k).transpose()), dt).transpose();
    pose = umeyama(seen, s.anchors, false);
  }
  s.pose = pose;
  s.tracking = true;
  T.transform(pose.scale, pose.rotation, pose.translation);
  r.alignment.method = "rigid onto the neutral view: base points, point-to-plane ICP, filtered over time";
  r.alignment.transform = pose;
  r.alignment.pairs = static_cast<int>(ids.size());
  r.alignment.rms_after = have_base ? residual_rms(pose, b.target(ids, Eigen::all), s.neutral.base.target(ids, Eigen::all)) : 0.0;

  // ---- base points in F's frame, filtered over time; a missing one holds its place ----
  BasePoints bf = b;
  for (int l = 0; l < b.size(); ++l) {
    if (b.ref_vertex[l] < 0) continue;  // a fixed anchor constrains nothing
    s.unseen[l] += dt;
    if (b.usable(l)) {
      bf.target.row(l) = s.filter[l](pose.apply(b.target.row(l).transpose()), s.unseen[l]).transpose();
      s.unseen[l] = 0;
      r.base_used.push_back(l);
    } else {
      bf.target.row(l) = s.filter[l].started ? s.filter[l].x : Vec3(s.R1.row(b.ref_vertex[l]).transpose());
      r.base_missing.push_back(l);
    }
  }
  r.ms_align = ms_since(t0);

  // ---- the fit, from the last frame's, deforming R0 ----
  t0 = Clock::now();
  const TransferResult fit = s.frame_fit->run(s.rest, T, bf, nullptr, &s.R1);
  s.R1 = fit.positions;
  if (!fit.iterations.empty()) r.pairs_found = fit.iterations.back().pairs_found, r.pairs_kept = fit.iterations.back().pairs_kept;
  r.ms_fit = ms_since(t0);

  // ---- R0 -> R1 onto F ----
  t0 = Clock::now();
  Points out = s.transfer->apply(F, s.R0, s.R1);
  if (!out.allFinite()) throw std::runtime_error("transfer '" + opt_.job.transfer.name + "' produced non-finite positions");
  // Over time, each vertex's offset from F (what the performance moves) is filtered as the base
  // points are: depth noise is fresh in every frame, and the fit would pass it on as jitter.
  // Before the guard, so that what the guard lets through is what is written.
  for (int v = 0; v < F.n_vertices(); ++v)
    out.row(v) = s.P0.row(v) + s.out_filter[v](Vec3((out.row(v) - s.P0.row(v)).transpose()), dt).transpose();
  if (opt_.job.schedule.guard) {
    int left = 0;
    out = untangle(F, out, 100, &r.untangled, &left, &s.allowed);
    if (left > 0) out = guard_toward(F, s.P0, out, 0, false, &r.held_back);
  }
  r.ms_transfer = ms_since(t0);
  return out;
}

std::string sequence_json(const SequenceOptions& opt, const SequenceTracker& tracker,
                          const std::vector<FrameReport>& frames, double ms_total) {
  using nlohmann::json;
  const JobOptions& job = opt.job;
  json j;
  j["inputs"] = {{"reference", job.reference}, {"base_reference", job.base_reference}, {"camera", job.camera},
                 {"frames", frames.size()}, {"fps", opt.fps}, {"vertices", tracker.reference().n_vertices()},
                 {"neutral", job.has_neutral() ? json(job.target_neutral) : json(opt.frames[opt.neutral_frame])}};
  j["pipeline"] = job.pipeline.str();
  j["transfer"] = job.transfer.str();
  j["per_frame"] = {{"iterations", opt.iterations}, {"icp", opt.icp}, {"pull", job.schedule.pull},
                    {"temporal_filter", {{"min_cutoff_hz", opt.min_cutoff}, {"beta", opt.beta}}}};
  j["neutral_fit"] = {{"alignment", alignment_json(tracker.neutral().alignment)},
                      {"target_points", tracker.neutral().T.size()},
                      {"warnings", tracker.neutral().warnings}, {"ms", tracker.ms_neutral()}};
  json list = json::array();
  double load = 0, align = 0, fit = 0, transfer = 0, write = 0;
  int missing = 0;
  for (const FrameReport& f : frames) {
    list.push_back({{"frame", f.index}, {"depth", f.depth}, {"base_points", f.base_points},
                    {"alignment", alignment_json(f.alignment)},
                    {"base_used", f.base_used.size()}, {"base_missing", f.base_missing},
                    {"target_points", f.target_points}, {"pairs_found", f.pairs_found}, {"pairs_kept", f.pairs_kept},
                    {"untangled", f.untangled}, {"held_back", f.held_back},
                    {"ms", {{"load", f.ms_load}, {"align", f.ms_align}, {"fit", f.ms_fit},
                            {"transfer", f.ms_transfer}, {"write", f.ms_write}}}});
    load += f.ms_load, align += f.ms_align, fit += f.ms_fit, transfer += f.ms_transfer, write += f.ms_write;
    missing += static_cast<int>(f.base_missing.size());
  }
  j["frames"] = list;
  j["totals"] = {{"frames", frames.size()}, {"base_points_missing", missing},
                 {"frames_per_second", frames.empty() ? 0.0 : 1000.0 * frames.size() / ms_total},
                 {"ms", {{"neutral", tracker.ms_neutral()}, {"load", load}, {"align", align}, {"fit", fit},
                         {"transfer", transfer}, {"write", write}, {"total", ms_total}}}};
  return j.dump(1) + "\n";
}

}  // namespace mimic
