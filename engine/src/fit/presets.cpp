// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
#include "mimic/fit/presets.hpp"

#include <cstdio>

#include "mimic/core/error.hpp"

namespace mimic {

const std::vector<Preset>& presets() {
  static const std::vector<Preset> table = [] {
    std::vector<Preset> t;
    Preset seed{"seed",
                "the seed slides' algorithm with the schedule README \"Measured: the seed pipeline\" documents, "
                "pinned: it stays this when the defaults change",
                "ratio+crossing+laplacian"};
    seed.iterations = 6, seed.radius_edges = 1.5, seed.relax = 2.0, seed.step = "linear", seed.pull = "auto";
    seed.guard_rings = 2, seed.base_rings = 3, seed.edge_unit = "mesh";
    t.push_back(seed);
    // One fit: the depth pulls along its normal, the base points lead, and the guard acts once
    // at the end rather than after every step, which held back whole regions for the rest of the
    // fit. The shape change is ARAP's with one global scale (as similar as possible): it keeps
    // F's metric, which places the skin between the base points, and lets B's face be smaller or
    // larger than A's. Five iterations of one local/global step each, every one going the whole
    // way (a fresh search after each step does more than a second step on the same pairs, and
    // costs less than the factorisation it saves), D of 3 edges and 5 times that at the last,
    // base points on two rings, the depth denoised over 5 x 5 pixels (docs/results.md, "A face from a
    // depth image").
    Preset one{"default", "one fit (no --target-neutral): two fits' search and filters, as-similar-as-possible "
                          "shape change (ARAP with one global scale), five full steps, the last searching 5 times "
                          "as far, the guard once at the end, the depth denoised",
               "closest:direction=mesh+distance+normal_angle+arap:base_weight=10,weight=0.3,scale=global,iterations=1"};
    one.iterations = 5, one.radius_edges = 3.0, one.relax = 5.0, one.step = "full", one.guard_once = true;
    one.edge_unit = "face";  // pull: the command's auto (plane for a depth image)
    one.base_rings = 2, one.depth_smooth = 2;
    t.push_back(one);
    Preset two{"two-fits", "two fits (with --target-neutral): the settings of README \"Two fits\", the depth with "
                           "little weight and pulling along the normal only, denoised",
               "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03"};
    two.pull = "plane", two.iterations = 3, two.edge_unit = "face", two.depth_smooth = 2;
    // R0 finds B's face as one fit does, but with a hundred times the depth's weight of R1: its
    // view shows B in full, with no motion to keep apart from the noise, and where R0 slides,
    // R1 - R0 is read off at the wrong point of the skin. ARAP with one global scale, since B's
    // face is not A's size (Laplacian coordinates keep A's, and left A's chin 18 mm below B's
    // on the shared jaw case, where the neutral view does not see under it).
    two.neutral_deform = "arap:base_weight=10,weight=3,scale=global,iterations=1";
    t.push_back(two);
    Preset video{"video", "a video's fits: two fits' settings, with the unmatched vertices held where the "
                          "base points put them (presets.hpp)", kSequencePipeline};
    video.pull = "plane", video.edge_unit = "face";
    t.push_back(video);
    return t;
  }();
  return table;
}

const Preset* find_preset(const std::string& name) {
  for (const Preset& p : presets())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::pair<std::string, std::string>> preset_options(const Preset& p) {
  std::vector<std::pair<std::string, std::string>> out{{"--pipeline", p.pipeline}};
  auto number = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  if (p.iterations) out.emplace_back("--iterations", std::to_string(*p.iterations));
  if (p.radius_edges) out.emplace_back("--radius-edges", number(*p.radius_edges));
  if (p.relax) out.emplace_back("--relax", number(*p.relax));
  if (p.step) out.emplace_back("--step", *p.step);
  if (p.pull) out.emplace_back("--pull", *p.pull);
  if (p.edge_unit) out.emplace_back("--edge-unit", *p.edge_unit);
  if (p.guard_rings) out.emplace_back("--guard-rings", std::to_string(*p.guard_rings));
  if (p.base_rings) out.emplace_back("--base-rings", std::to_string(*p.base_rings));
  if (p.guard_once) out.emplace_back("--guard-once", "");
  if (p.depth_smooth) out.emplace_back("--depth-smooth", std::to_string(*p.depth_smooth));
  if (p.neutral_deform) out.emplace_back("--neutral-deform", *p.neutral_deform);
  return out;
}

void resolve_pipeline(const std::string& text, JobOptions& job,
                      const std::function<bool(const std::string& option)>& given) {
  const Preset* p = find_preset(text);
  if (!p) {
    if (text.find('+') == std::string::npos) {
      std::string names;
      for (const Preset& q : presets()) names += (names.empty() ? "" : ", ") + q.name;
      throw InputError("pipeline '" + text + "' is no preset (" + names +
                       ") and no spec corr+[filter+...]+deform; 'mimic list' shows both");
    }
    job.pipeline = PipelineSpec::parse(text);
    return;
  }
  auto set = [&](const auto& value, auto& field, const char* option) {
    if (value && !given(option)) field = *value;
  };
  SchedulerOptions& s = job.schedule;
  set(p->iterations, s.iterations, "--iterations");
  // A user's --radius sets D itself, so the preset's D in edge lengths would not apply anyway.
  set(p->radius_edges, s.radius_edges, "--radius-edges");
  set(p->relax, s.relax, "--relax");
  set(p->step, s.step, "--step");
  set(p->pull, s.pull, "--pull");
  set(p->edge_unit, s.edge_unit, "--edge-unit");
  set(p->guard_rings, s.guard_rings, "--guard-rings");
  set(p->base_rings, s.base_rings, "--base-rings");
  if (p->guard_once) s.guard_once = true;  // moot under --no-guard, which turns every guard off
  set(p->depth_smooth, job.depth.smooth, "--depth-smooth");
  if (p->neutral_deform && !given("--neutral-deform")) job.neutral_deformation = StrategySpec::parse(*p->neutral_deform);
  job.pipeline = PipelineSpec::parse(p->pipeline);
}

}  // namespace mimic
