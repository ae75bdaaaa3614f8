// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
#include "mimic/fit/job.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mimic/core/error.hpp"
#include "mimic/fit/guard.hpp"
#include "fit/detect_detail.hpp"
#include "fit/report_json.hpp"

namespace mimic {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
std::string stem(const std::string& path) {
  const std::string ext = extension(path);
  return ext.empty() ? path : path.substr(0, path.size() - ext.size());
}

}  // namespace

std::vector<int> alignment_base_ids(const BasePoints& base, const std::string& spec, bool& robust) {
  robust = spec == "all";
  if (spec != "auto") return base.select(spec);
  std::vector<int> ids = base.select(kStableBasePoints);
  if (ids.size() >= 4) return ids;
  robust = true;
  return base.usable_ids();
}


using namespace fit_detail;

void read_view(const JobOptions& opt, Target& T, BasePoints& base, Detector* detector, BaseDetection* detection) {
  const bool depth = extension(opt.target) == ".png";
  DepthImage image;
  Camera cam;
  if (depth || !opt.camera.empty()) {
    if (opt.camera.empty()) input_error(opt.target, "a depth image needs --camera camera.json");
    cam = read_camera(opt.camera);
  }
  if (depth) {
    image = read_depth_png(opt.target);
    T = depth_to_target(image, cam, opt.depth, opt.target);
  } else {
    T = read_target(opt.target);
  }
  Eigen::MatrixX2d pixels;
  if (opt.detects()) {
    if (!depth) input_error(opt.target, "base points can be detected in a depth image (.png) only; give --base-target");
    detect_base_points(opt, image, cam, base, detector, pixels, detection);
    base.target.setConstant(pixels.rows(), 3, std::numeric_limits<double>::quiet_NaN());
    if (base.names.size() != size_t(base.size())) base.names.resize(base.size());
    for (int l = 0; l < base.size(); ++l)
      if (base.names[l].empty()) base.names[l] = base_point_names()[l];
  } else {
    read_target_base(opt.base_target, base, depth ? &pixels : nullptr);
  }
  if (depth)
    for (int l = 0; l < pixels.rows(); ++l) {
      if (!pixels.row(l).allFinite()) continue;
      const double u = pixels(l, 0), v = pixels(l, 1);
      // A detector's point off the image is a point not found; a file's is the user's mistake.
      if (u < -0.5 || v < -0.5 || u > cam.width - 0.5 || v > cam.height - 0.5) {
        if (opt.detects()) continue;
        input_error(opt.base_target, "base point " + std::to_string(l) + ": pixel (" + std::to_string(u) + ", " +
                                         std::to_string(v) + ") is outside the " + std::to_string(cam.width) + "x" +
                                         std::to_string(cam.height) + " image");
      }
      if (l < base.target.rows()) base.target.row(l) = depth_pixel_point(image, cam, u, v).transpose();
    }
  // On a denoised depth image the base points take its depth too: a detector's point, or the
  // case's, is one pixel's depth with that pixel's noise (docs/results.md, "Base points").
  if (depth && opt.depth.smooth > 0) onto_depth_surface(T, cam, base.target);
}

Inputs load_inputs(const JobOptions& opt, const Inputs* reference, Detector* detector, Detector* reference_detector) {
  const auto t0 = Clock::now();
  Inputs in;
  if (reference) {
    in.F = reference->F;
    in.base.ref_vertex = reference->base.ref_vertex;
    in.base.ref_anchor = reference->base.ref_anchor;
    in.base.names = reference->base.names;
  } else {
    in.F = read_mesh(opt.reference);
    const auto t_base = Clock::now();
    if (opt.detects_reference())
      in.reference_detected = fit_detail::detect_reference_base(opt, in.F, reference_detector, in.base);
    else
      read_reference_base(opt.base_reference, in.F, in.base);
    in.ms_reference_base = ms_since(t_base);
  }
  read_view(opt, in.T, in.base, detector, opt.detects() ? &in.detection.emplace() : nullptr);
  for (int l = 0; l < in.base.size(); ++l)
    if (in.base.ref_vertex[l] < 0 && in.base.ref_anchor.row(l).allFinite())
      in.warnings.push_back(opt.base_reference + ": base point " + std::to_string(l) +
                            " is not on a vertex; it is a fixed anchor and is not constrained");
  // What the messages call the target's base points: their file, or where they were found.
  const std::string base_target = in.detection ? "the base points detected in " + in.detection->on : opt.base_target;
  in.base.validate(opt.base_reference, base_target, &in.warnings);
  // A rigid alignment keeps T's scale, so a mesh in mm and a target in m would fit nothing.
  if (opt.align != "similarity") in.base.check_scale(opt.base_reference, base_target);
  in.ms_load = ms_since(t0);

  const auto t1 = Clock::now();
  bool robust = false;
  const std::vector<int> ids = alignment_base_ids(in.base, opt.align_points, robust);
  if (ids.size() < 3)
    input_error(opt.base_reference, "--align-points '" + opt.align_points + "' picks " + std::to_string(ids.size()) +
                                        " usable base point(s); the alignment needs at least 3");
  Points src(ids.size(), 3), dst(ids.size(), 3);
  for (size_t i = 0; i < ids.size(); ++i) {
    src.row(i) = in.base.target.row(ids[i]);
    dst.row(i) = in.base.ref_anchor.row(ids[i]);
  }
  in.alignment = align_base_points(src, dst, opt.align, 3.0, robust);
  if (!robust) in.alignment.method += " on " + std::to_string(ids.size()) + " chosen base points";
  if (opt.icp > 0 && opt.align != "none") {
    Points moved = in.T.points;
    for (long j = 0; j < moved.rows(); ++j) moved.row(j) = in.alignment.transform.apply(moved.row(j).transpose()).transpose();
    in.alignment.transform = compose(in.alignment.transform, icp_refine(moved, in.F.positions(), opt.icp));
    in.alignment.method += "+icp";
    // ICP moved T off the base-point fit: report the residual of the transform applied.
    in.alignment.rms_after = residual_rms(in.alignment.transform, src, dst);
  }
  const Similarity& S = in.alignment.transform;
  if (opt.align != "none") {
    in.T.transform(S.scale, S.rotation, S.translation);
    for (int l = 0; l < in.base.size(); ++l)
      if (in.base.target.row(l).allFinite()) in.base.target.row(l) = S.apply(in.base.target.row(l).transpose()).transpose();
  }
  if (in.alignment.inliers < in.alignment.pairs)
    in.warnings.push_back(base_target + ": alignment treated " +
                          std::to_string(in.alignment.pairs - in.alignment.inliers) + " base point(s) as outliers");
  in.ms_align = ms_since(t1);
  return in;
}

void align_to_neutral(Inputs& expr, const Inputs& neutral, const JobOptions& opt) {
  const auto t0 = Clock::now();
  // Base points first, for a start near the answer: the ones both views have, chosen as for
  // the alignment to A (the nose and the eye corners by default).
  BasePoints both = expr.base;
  for (int l = 0; l < both.size(); ++l)
    if (!neutral.base.usable(l)) both.target.row(l).setConstant(std::numeric_limits<double>::quiet_NaN());
  bool robust = false;
  const std::vector<int> ids = alignment_base_ids(both, opt.align_points, robust);
  if (ids.size() < 3) return;  // keep the alignment to A
  const Similarity back = expr.alignment.transform.inverse();  // F's frame -> expression camera
  Points src(ids.size(), 3), dst(ids.size(), 3);
  for (size_t i = 0; i < ids.size(); ++i) {
    src.row(i) = back.apply(expr.base.target.row(ids[i]).transpose()).transpose();
    dst.row(i) = neutral.base.target.row(ids[i]);
  }
  AlignmentReport rep = align_base_points(src, dst, "rigid", 3.0, robust);
  rep.method = "rigid onto the neutral view, " + std::to_string(ids.size()) + " base points";
  Similarity delta = compose(back, rep.transform);
  expr.T.transform(delta.scale, delta.rotation, delta.translation);
  // Then the surfaces: both views show B's own face, so away from what the expression moved
  // they agree exactly, where the base points carry their detection error and the expression
  // moves some of them (a smile widens the nose, a squint the eye corners). On the shared cases
  // this takes B's relative head pose from 0.6-3.4 mm off to under 0.5 mm.
  if (opt.neutral_icp > 0) {
    // Only the expression view's points on or near A's head take part: a static background
    // would otherwise be the larger rigid part, and hold the head where the camera is.
    const Points P = expr.F.positions();
    const PointIndex head(P);
    const double size = (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();  // F's box diagonal
    const double reach = 0.1 * size;
    // A rigid motion has 6 degrees of freedom: a few thousand points spread over the face fix
    // it as well as all of a depth image's (its noise goes as 1/sqrt(n): about 10 µm at 8000
    // points with 1 mm of depth noise), at a fraction of the nearest-point queries. Rounds stop
    // once none moves a point by more than 1e-5 of F's size (3 µm on a head).
    constexpr int kIcpPoints = 8000;
    const int stride = std::max(1, (expr.T.size() + kIcpPoints - 1) / kIcpPoints);
    std::vector<int> near;
    for (int j = 0; j < expr.T.size(); j += stride)
      if (head.nearest(expr.T.points.row(j).transpose(), reach) >= 0) near.push_back(j);
    const Similarity more =
        icp_point_to_plane(expr.T.points(near, Eigen::all), neutral.T, opt.neutral_icp, 0.5, 1e-5 * size);
    expr.T.transform(more.scale, more.rotation, more.translation);
    delta = compose(delta, more);
    rep.transform = compose(rep.transform, more);
    rep.method += " + point-to-plane ICP on B's two surfaces";
    rep.rms_after = residual_rms(rep.transform, src, dst);  // the base points' residual under the final transform
  }
  for (int l = 0; l < expr.base.size(); ++l)
    if (expr.base.target.row(l).allFinite())
      expr.base.target.row(l) = delta.apply(expr.base.target.row(l).transpose()).transpose();
  expr.alignment = rep;
  expr.ms_align += ms_since(t0);
}

PipelineSpec JobOptions::neutral_pipeline() const {
  PipelineSpec p = pipeline;
  if (!neutral_deformation.name.empty()) p.deformation = neutral_deformation;
  return p;
}

JobOptions JobOptions::neutral_view() const {
  JobOptions o = *this;
  o.target = target_neutral;
  o.base_target = base_target_neutral;
  o.image = image_neutral;
  if (!camera_neutral.empty()) o.camera = camera_neutral;
  o.target_neutral.clear();
  return o;
}

Target neutral_surface(const Inputs& neutral) {
  return neutral.T.renormalised(40, neutral.alignment.transform.translation);
}

SkinSlide skin_slide(const JobOptions& opt, const FitLengths& lengths, const Inputs& neutral,
                     const Points& R0, const Target* surface) {
  if (!(opt.flow_spacing >= 0)) throw InputError("--flow-spacing must be 0 (off) or more");
  if (opt.flow_spacing == 0) return {};
  DepthFlowOptions fo;
  fo.spacing = opt.flow_spacing * lengths.unit_edge;
  fo.prior = opt.flow_prior;
  fo.rounds = opt.flow_rounds;
  fo.max_samples = opt.flow_samples;
  const double reach = lengths.radius;
  if (surface) return SkinSlide(neutral.F, R0, *surface, reach, fo);
  // A denoised depth image has its planes' normals already (DepthOptions::smooth): on the
  // shared cases they slide as well as 40 neighbours' do, and cost nothing more.
  if (opt.depth.smooth > 0 && extension(opt.target_neutral) == ".png") return SkinSlide(neutral.F, R0, neutral.T, reach, fo);
  return SkinSlide(neutral.F, R0, neutral_surface(neutral), reach, fo);
}

JobPlan make_plan(const Registry& registry, const JobOptions& opt) {
  JobPlan plan;
  plan.schedule = opt.schedule;
  // With two fits, R0 and R1 are measurements of B and the result is their change put onto F,
  // so the guard watches that result rather than the fits: a fit may touch itself where B's
  // face does (a mouth corner) without that reaching R.
  if (opt.has_neutral()) plan.schedule.guard = false;
  plan.fit = std::make_unique<Scheduler>(make_pipeline(registry, opt.pipeline), plan.schedule);
  if (opt.has_neutral()) {
    plan.transfer = registry.transfer.create(opt.transfer);
    plan.neutral_fit = std::make_unique<Scheduler>(make_pipeline(registry, opt.neutral_pipeline()), plan.schedule);
  }
  return plan;
}

JobResult run_job(const Registry& registry, const JobOptions& opt, const Inputs& in, const Inputs* neutral,
                  Observer* observer, const std::function<void(const char*)>& before_fit) {
  const auto t0 = Clock::now();
  if (opt.has_neutral() != (neutral != nullptr)) throw std::logic_error("run_job: neutral inputs mismatch");
  // Every strategy is built first: an unknown name or parameter fails before any work.
  JobPlan plan = make_plan(registry, opt);
  const SchedulerOptions& schedule = plan.schedule;
  Scheduler& fit = *plan.fit;
  Transfer* transfer = plan.transfer.get();
  JobResult r;
  if (neutral) {
    if (before_fit) before_fit("neutral");
    r.neutral_fit = std::make_unique<TransferResult>(plan.neutral_fit->run(neutral->F, neutral->T, neutral->base, observer));
    if (r.neutral_fit->cancelled) return r;
  }
  if (before_fit) before_fit("expression");
  if (neutral && opt.track) {
    // Track the expression from R0: the second fit deforms B's neutral face as the first fit
    // found it, R0 being both its start and its rest shape. Its regulariser then charges only the
    // expression's change, not A's identity turning into B's again, and whatever of A the first
    // fit left stays as it was and cancels in R1 - R0. (Starting from R0 with F as the rest
    // shape measured 2.37 / 2.39 mm on the shared cases, clean / noisy, against 2.33 / 2.33.)
    // D, in mean edges, then follows R0's edges, which differ from F's by B's scale alone.
    r.fit = fit.run(in.F.at_rest(r.neutral_fit->positions), in.T, in.base, observer);
  } else {
    r.fit = fit.run(in.F, in.T, in.base, observer);
  }
  r.positions = r.fit.positions;
  if (transfer && !r.fit.cancelled) {
    const auto t1 = Clock::now();
    transfer->precompute(in.F);
    r.positions = transfer->apply(in.F, r.neutral_fit->positions, r.fit.positions);
    if (!r.positions.allFinite()) throw std::runtime_error("transfer '" + opt.transfer.name + "' produced non-finite positions");
    // The fits see the motion across the skin; along it the depth still shows where B's
    // neutral surface went (docs/two-fits.md).
    const SkinSlide slide = skin_slide(opt, fit_lengths(schedule, neutral->F, neutral->base), *neutral, r.neutral_fit->positions);
    if (!slide.empty()) r.positions += slide.offsets(r.fit.positions, in.T);
    r.slide_nodes = slide.nodes();
    if (opt.gate.on()) {
      const double reach = fit_lengths(schedule, in.F.at_rest(r.neutral_fit->positions), in.base).radius;
      const Eigen::VectorXd g = change_gate(in.F, r.fit.positions, in.T, neutral->T, reach, opt.gate);
      const Points P = in.F.positions();
      r.positions = P + g.asDiagonal() * (r.positions - P);
      r.gate_mean = g.mean();
    }
    // Parts that touch in F and that the expression presses together move together first
    // (untangle); the guard then holds back whatever still crosses, which on the shared cases is
    // nothing. Crossings only: a real expression flips a few of F's triangles (the shared ground
    // truths flip 10-36), where a fit that flips them is crumpling. And no rings: this is one
    // step from F, and holding back only the crossing triangles keeps the rest of the expression.
    if (opt.schedule.guard) {
      int left = 0;
      r.positions = untangle(in.F, r.positions, opt.untangle_rounds, &r.transfer_untangled, &left);
      if (left > 0 || opt.untangle_rounds == 0) r.positions = guard_toward(in.F, in.F.positions(), r.positions, 0, false, &r.transfer_held_back);
    }
    r.ms_transfer = ms_since(t1);
  }
  r.ms_total = ms_since(t0);
  return r;
}


std::string format_ranges(const std::vector<int>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size();) {
    size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    s += (s.empty() ? "" : ", ") + std::to_string(ids[i]) + (j > i ? "-" + std::to_string(ids[j]) : "");
    i = j + 1;
  }
  return s.empty() ? "none" : s;
}

nlohmann::json alignment_json(const AlignmentReport& a) {
  const Similarity& S = a.transform;
  return {{"method", a.method},
          {"scale", S.scale},
          {"rotation", {{S.rotation(0, 0), S.rotation(0, 1), S.rotation(0, 2)},
                        {S.rotation(1, 0), S.rotation(1, 1), S.rotation(1, 2)},
                        {S.rotation(2, 0), S.rotation(2, 1), S.rotation(2, 2)}}},
          {"translation", {S.translation.x(), S.translation.y(), S.translation.z()}},
          {"pairs", a.pairs}, {"inliers", a.inliers},
          {"rms_before", a.rms_before}, {"rms_after", a.rms_after}};
}

namespace {

nlohmann::json iterations_json(const TransferResult& result, const std::vector<std::string>& fnames,
                               nlohmann::json& totals) {
  nlohmann::json iters = nlohmann::json::array();
  double search = 0, filter = 0, deform = 0, guard = 0, measure = 0;
  std::vector<const IterationReport*> all;  // the warm start as iteration 0, when it ran
  if (result.warm_start.step > 0) all.push_back(&result.warm_start);
  for (const auto& r : result.iterations) all.push_back(&r);
  for (const IterationReport* it : all) {
    const IterationReport& r = *it;
    nlohmann::json rej = nlohmann::json::object();
    for (size_t f = 0; f < r.rejected.size(); ++f) rej[fnames[f]] = r.rejected[f];
    iters.push_back({{"k", r.k}, {"radius", r.radius}, {"step", r.step}, {"pairs_found", r.pairs_found},
                     {"pairs_kept", r.pairs_kept}, {"rejected", rej}, {"unmatched_count", r.unmatched.size()},
                     {"unmatched", r.unmatched}, {"rms", r.rms},
                     {"held_back", r.held_back}, {"guard_rounds", r.guard_rounds}, {"untangled", r.untangled},
                     {"ms", {{"search", r.ms_search}, {"filter", r.ms_filter}, {"deform", r.ms_deform},
                             {"guard", r.ms_guard}, {"measure", r.ms_measure}}}});
    search += r.ms_search, filter += r.ms_filter, deform += r.ms_deform, guard += r.ms_guard, measure += r.ms_measure;
  }
  auto add = [&](const char* k, double v) { totals[k] = totals.value(k, 0.0) + v; };
  add("search", search), add("filter", filter), add("deform", deform), add("guard", guard), add("measure", measure);
  return iters;
}

}  // namespace


void add_outputs(OutputBatch& batch, const std::string& out, const JobOptions& opt, const Inputs& in,
                 const Inputs* neutral, const JobResult& job) {
  const TransferResult& result = job.fit;
  batch.mesh(out, in.F, job.positions);
  const std::string base = stem(out);
  if (job.neutral_fit) {
    batch.mesh(base + ".fit_neutral" + extension(out), in.F, job.neutral_fit->positions);
    batch.mesh(base + ".fit_expression" + extension(out), in.F, result.positions);
  }
  std::vector<std::string> fnames;
  for (const auto& f : opt.pipeline.filters) fnames.push_back(f.name);

  // Numbers as a stream with precision 9 writes them (%.9g), without the stream: tens of
  // thousands of rows took about 12 ms through one.
  char buf[32];
  auto num = [&buf](std::string& s, double x) {
    s.append(buf, std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 9).ptr);
  };
  std::string corr = "target,vertex,error,rejected_by\n";
  std::vector<char> listed(in.T.size(), 0);
  for (size_t i = 0; i < result.pairs.size(); ++i) {
    const Pair& p = result.pairs[i];
    listed[p.target] = 1;
    corr += std::to_string(p.target) + ',' + std::to_string(p.vertex) + ',';
    num(corr, p.error);
    corr += ',' + (result.status[i] == kKept ? std::string() : fnames[result.status[i]]) + '\n';
  }
  for (int j = 0; j < in.T.size(); ++j)
    if (!listed[j]) corr += std::to_string(j) + ",-1,,no_candidate\n";
  batch.text(base + ".correspondence.csv", corr);
  if (!in.reference_detected.empty()) batch.text(base + ".base_ref.txt", in.reference_detected);
  // Detected base points as a file a user can correct and give back (--base-target FILE).
  for (const auto& [view, inputs] : {std::pair{"base_target", &in}, std::pair{"base_target_neutral", neutral}})
    if (inputs && inputs->detection) batch.text(base + "." + view + ".txt", detected_base_file(*inputs));

  std::string disp = "vertex,dx,dy,dz\n";
  const Points P0 = in.F.positions();
  for (int v = 0; v < in.F.n_vertices(); ++v) {
    const Vec3 d = (job.positions.row(v) - P0.row(v)).transpose();
    disp += std::to_string(v);
    for (int c = 0; c < 3; ++c) {
      disp += ',';
      num(disp, d[c]);
    }
    disp += '\n';
  }
  batch.text(base + ".displacement.csv", disp);

  using nlohmann::json;
  json j;
  j["inputs"] = {{"reference", opt.reference}, {"target", opt.target}, {"camera", opt.camera},
                 {"base_reference", opt.detects_reference() ? "detected: " + base + ".base_ref.txt" : opt.base_reference}, {"base_target", opt.base_target},
                 {"vertices", in.F.n_vertices()}, {"target_points", in.T.size()},
                 {"base_points", in.base.size()}, {"base_points_usable", in.base.usable_ids().size()}};
  if (extension(opt.target) == ".png") j["inputs"]["depth_smooth_pixels"] = opt.depth.smooth;
  j["pipeline"] = opt.pipeline.str();
  const FitLengths lengths = fit_lengths(opt.schedule, in.F, in.base);
  j["schedule"] = {{"iterations", opt.schedule.iterations}, {"radius", lengths.radius},
                   {"edge_unit", opt.schedule.edge_unit}, {"unit_edge", lengths.unit_edge},
                   {"relax", opt.schedule.relax}, {"step", opt.schedule.step}, {"pull", opt.schedule.pull},
                   {"guard", opt.schedule.guard}, {"guard_once", opt.schedule.guard && opt.schedule.guard_once}};
  j["alignment"] = alignment_json(in.alignment);
  if (in.detection) j["base_points_detected"] = detection_json(in);
  j["warnings"] = in.warnings;
  json ms = {{"load", in.ms_load}, {"align", in.ms_align}};
  if (job.neutral_fit) {
    json nt = {{"target", opt.target_neutral}, {"base_target", opt.base_target_neutral},
               {"pipeline", opt.neutral_pipeline().str()},
               {"target_points", neutral->T.size()}, {"alignment", alignment_json(neutral->alignment)},
               {"base_points_detected", neutral->detection ? detection_json(*neutral) : nlohmann::json()},
               {"warnings", neutral->warnings}};
    nt["iterations"] = iterations_json(*job.neutral_fit, fnames, ms);
    j["neutral_fit"] = nt;
    j["transfer"] = opt.transfer.str();
    j["transfer_untangled"] = job.transfer_untangled;
    j["transfer_slide"] = {{"spacing_edges", opt.flow_spacing}, {"prior", opt.flow_prior}, {"rounds", opt.flow_rounds},
                           {"nodes", job.slide_nodes}};
    j["transfer_held_back"] = job.transfer_held_back;
    j["transfer_gate"] = {{"still", opt.gate.still}, {"moved", opt.gate.moved}, {"rings", opt.gate.rings},
                          {"smooth_edges", opt.gate.smooth}, {"mean_weight", job.gate_mean}};
    ms["load"] = in.ms_load + neutral->ms_load;
    ms["align"] = in.ms_align + neutral->ms_align;
  }
  j["iterations"] = iterations_json(result, fnames, ms);
  const Points& R = job.positions;
  double max_disp = 0, mean_disp = 0;
  for (int v = 0; v < R.rows(); ++v) {
    const double d = (R.row(v) - P0.row(v)).norm();
    max_disp = std::max(max_disp, d);
    mean_disp += d / R.rows();
  }
  ms["precompute"] = result.ms_precompute + (job.neutral_fit ? job.neutral_fit->ms_precompute : 0.0);
  ms["transfer"] = job.ms_transfer;
  ms["total"] = job.ms_total + in.ms_load + in.ms_align + (neutral ? neutral->ms_load + neutral->ms_align : 0.0);
  j["totals"] = {{"iterations", result.iterations.size()},
                 {"final_rms", result.iterations.empty() ? std::numeric_limits<double>::quiet_NaN() : result.iterations.back().rms},  // null unless --rms
                 {"mean_displacement", mean_disp},
                 {"max_displacement", max_disp},
                 {"ms", ms}};
  batch.text(base + ".report.json", j.dump(1) + "\n");
}

}  // namespace mimic
