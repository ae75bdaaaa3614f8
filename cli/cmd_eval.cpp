// `mimic eval`: compare a result with a ground truth of the same topology.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "mimic/eval/evaluation.hpp"
#include "mimic/geometry/crossings.hpp"

namespace mimic::cli {

nlohmann::json shape_json(const ShapeError& s, double mm) {
  nlohmann::json j = {{"all_mean_mm", s.all.mean * mm}, {"all_p95_mm", s.all.p95 * mm}, {"all_max_mm", s.all.max * mm}};
  if (s.face.count > 0)
    j.update({{"face_mean_mm", s.face.mean * mm}, {"face_p95_mm", s.face.p95 * mm}, {"face_max_mm", s.face.max * mm},
              {"face_vertices", s.face.count}});
  return j;
}

std::string shape_text(const ShapeError& s, double mm) {
  char b[96];
  int n = std::snprintf(b, sizeof b, "all %.3f", s.all.mean * mm);
  if (s.face.count > 0) std::snprintf(b + n, sizeof b - n, ", face %.3f", s.face.mean * mm);
  return b;
}

nlohmann::json evaluation_json(const Evaluation& e, double mm) {
  nlohmann::json j = {{"shape", shape_json(e.shape, mm)},
                      {"mean_mm", e.all.mean * mm},           {"p95_mm", e.all.p95 * mm},
                      {"max_mm", e.all.max * mm},             {"rms_mm", e.all.rms * mm},
                      {"rigid_mean_mm", e.rigid.mean * mm},   {"rigid_p95_mm", e.rigid.p95 * mm},
                      {"rigid_max_mm", e.rigid.max * mm},     {"rigid_rms_mm", e.rigid.rms * mm},
                      {"flipped_triangles", e.flipped},       {"self_intersections", e.self_intersections},
                      {"self_intersections_reference", e.self_intersections_reference},
                      {"self_intersections_introduced", e.self_intersections_introduced},
                      {"vertices", e.all.count}};
  if (e.moving_count > 0)
    j.update({{"moving_vertices", e.moving_count}, {"moving_mean_mm", e.moving.mean * mm},
              {"moving_p95_mm", e.moving.p95 * mm}, {"moving_max_mm", e.moving.max * mm}});
  if (e.shape_reference.all.count > 0) j["shape_do_nothing"] = shape_json(e.shape_reference, mm);
  if (std::isfinite(e.fit_rms)) j["fit_rms_mm"] = e.fit_rms * mm;
  return j;
}

std::string evaluation_line(const Evaluation& e, double mm) {
  char b[640];
  // The shape leads: the raw distances below are dominated by where R sits (the pose).
  std::string shape = "shape " + shape_text(e.shape, mm) + " mm";
  if (e.shape_reference.all.count > 0) shape += " (doing nothing: " + shape_text(e.shape_reference, mm) + ")";
  int n = std::snprintf(b, sizeof b, "%s | mean %.3f mm, p95 %.3f, max %.3f | rigid mean %.3f", shape.c_str(),
                        e.all.mean * mm, e.all.p95 * mm, e.all.max * mm, e.rigid.mean * mm);
  if (e.moving_count > 0)
    n += std::snprintf(b + n, sizeof b - n, " | moving (%d vertices) mean %.3f", e.moving_count, e.moving.mean * mm);
  if (std::isfinite(e.fit_rms)) n += std::snprintf(b + n, sizeof b - n, " | fit rms %.3f mm", e.fit_rms * mm);
  std::snprintf(b + n, sizeof b - n, " | flipped %d | self-intersections %d (%d new, reference %d)", e.flipped,
                e.self_intersections, e.self_intersections_introduced, e.self_intersections_reference);
  return b;
}

Command add_eval(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("eval", "compare a result mesh R with a ground truth G of the same topology");
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  struct State {
    std::string result, truth, json;
    JobOptions job;
    double unit_mm = 1000.0, moving_mm = 1.0;
    int face_vertices = -1;  // -1: the ICT narrow face on an ICT mesh, none otherwise (face_subset)
  };
  auto st = std::make_shared<State>();
  cmd->add_option("--result", st->result, "R, the mesh to judge")->required();
  cmd->add_option("--truth", st->truth, "G, the ground truth, same topology")->required();
  cmd->add_option("--reference", st->job.reference, "F, for the moving vertices and for flips (else against G)");
  cmd->add_option("--target", st->job.target, "T, for the fit (RMS from T's points to R); needs --reference and base points");
  cmd->add_option("--camera", st->job.camera, "camera.json, for a depth PNG target");
  cmd->add_option("--base-ref", st->job.base_reference, "base points on F, to align T as transfer does");
  cmd->add_option("--base-target", st->job.base_target, "base points on T");
  cmd->add_option("--align", st->job.align, "how transfer aligned T")->check(CLI::IsMember({"none", "rigid", "similarity"}))->capture_default_str();
  cmd->add_option("--align-points", st->job.align_points, "the base points transfer aligned on")->capture_default_str();
  cmd->add_option("--json", st->json, "also write the figures to this JSON file");
  cmd->add_option("--unit-mm", st->unit_mm, "millimetres per world unit (the face data is in metres)")->capture_default_str();
  cmd->add_option("--moving-mm", st->moving_mm, "a vertex 'moves' where |G - F| exceeds this, mm")->capture_default_str();
  add_face_option(*cmd, st->face_vertices);
  add_depth_options(*cmd, st->job.depth);
  return {cmd, [&g, st, cmd] {
    // These say how to read and align T: without --target, or the depth options without a depth
    // image, they would be accepted and change nothing.
    const std::string& T = st->job.target;
    for (const char* option : {"--base-ref", "--base-target", "--align", "--align-points"})
      if (cmd->count(option) > 0 && T.empty())
        throw InputError(std::string(option) + " reads or aligns the target for the fit RMS, and there is no --target");
    check_depth_options(*cmd, T);
    check_align_points(*cmd, st->job.align);
    const Mesh R = read_mesh(st->result);
    const Mesh G = read_mesh(st->truth);
    check_same_topology(G, st->truth, R, st->result);
    Points F;
    std::unique_ptr<Inputs> in;
    if (!st->job.target.empty()) {
      if (st->job.reference.empty() || st->job.base_reference.empty() || st->job.base_target.empty())
        throw InputError("eval --target needs --reference, --base-ref and --base-target to align T as transfer does");
      in = std::make_unique<Inputs>(load_inputs(st->job));
    }
    if (!st->job.reference.empty()) {
      const Mesh Fm = in ? in->F : read_mesh(st->job.reference);
      check_same_topology(G, st->truth, Fm, st->job.reference);
      F = Fm.positions();
    }
    const Evaluation e = evaluate(R, R.positions(), G.positions(), F.rows() ? &F : nullptr, in ? &in->T : nullptr,
                                  st->moving_mm / st->unit_mm,
                                  face_subset(st->face_vertices, G.n_vertices(), "--face-vertices"));
    std::cout << st->result << " vs " << st->truth << ": " << evaluation_line(e, st->unit_mm) << "\n";
    if (!st->json.empty()) {
      OutputBatch batch;
      batch.text(st->json, evaluation_json(e, st->unit_mm).dump(1) + "\n");
      batch.commit();
    }
    (void)g;
    return 0;
  }};
}

}  // namespace mimic::cli
