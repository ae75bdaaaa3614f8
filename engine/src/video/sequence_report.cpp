// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This file: a video's report, sequence.json.
#include <nlohmann/json.hpp>

#include "mimic/video/sequence.hpp"
#include "fit/report_json.hpp"

namespace mimic {

std::string sequence_json(const SequenceOptions& opt, const SequenceTracker& tracker,
                          const std::vector<FrameReport>& frames, double ms_total) {
  using nlohmann::json;
  const JobOptions& job = opt.job;
  json j;
  j["inputs"] = {{"reference", job.reference}, {"base_reference", job.detects_reference() ? std::string("detected: A.base_ref.txt") : job.base_reference}, {"camera", job.camera},
                 {"frames", frames.size()}, {"fps", opt.fps}, {"vertices", tracker.reference().n_vertices()},
                 {"neutral", job.has_neutral() ? json(job.target_neutral) : json(opt.frames[opt.neutral_frame])}};
  j["pipeline"] = job.pipeline.str();
  j["transfer"] = job.transfer.str();
  j["per_frame"] = {{"iterations", opt.iterations}, {"icp", opt.icp}, {"pull", job.schedule.pull},
                    {"depth_smooth_pixels", opt.job.depth.smooth},
                    {"low_pass", {{"cutoff_hz", opt.cutoff}, {"look_ahead_frames", tracker.look_ahead()}}},
                    {"flow", {{"spacing_edges", opt.job.flow_spacing}, {"prior", opt.job.flow_prior}, {"rounds", opt.job.flow_rounds},
                              {"cutoff_hz", opt.flow_cutoff},
                              {"nodes", tracker.flow_nodes()}}}};
  j["neutral_fit"] = {{"pipeline", job.neutral_pipeline().str()},
                      {"alignment", alignment_json(tracker.neutral().alignment)},
                      {"target_points", tracker.neutral().T.size()},
                      {"rest_frames", tracker.rest_frames()},
                      {"warnings", tracker.neutral().warnings}, {"ms", tracker.ms_neutral()}};
  const auto& cost = tracker.ms_neutral_parts();
  j["neutral_fit"]["ms_parts"] = {{"base_ref", cost.base_ref}, {"detect", cost.detect}, {"load", cost.load},
                                  {"fit", cost.fit}, {"precompute", cost.precompute}, {"rest", cost.rest}};
  json list = json::array();
  double load = 0, align = 0, fit = 0, transfer = 0, write = 0, detect = 0;
  int missing = 0, lost = 0;
  for (const FrameReport& f : frames) {
    list.push_back({{"frame", f.index}, {"depth", f.depth}, {"base_points", f.base_points},
                    {"alignment", alignment_json(f.alignment)},
                    {"base_used", f.base_used.size()}, {"base_missing", f.base_missing},
                    {"target_points", f.target_points}, {"pairs_found", f.pairs_found}, {"pairs_kept", f.pairs_kept},
                    {"untangled", f.untangled}, {"held_back", f.held_back},
                    {"face_found", opt.detects() ? nlohmann::json(f.detected) : nlohmann::json()},
                    {"ms", {{"load", f.ms_load}, {"detect", f.ms_detect}, {"align", f.ms_align}, {"fit", f.ms_fit},
                            {"transfer", f.ms_transfer}, {"write", f.ms_write}}}});
    load += f.ms_load, align += f.ms_align, fit += f.ms_fit, transfer += f.ms_transfer, write += f.ms_write;
    missing += static_cast<int>(f.base_missing.size());
    detect += f.ms_detect, lost += opt.detects() && !f.detected;
  }
  j["frames"] = list;
  j["totals"] = {{"frames", frames.size()}, {"base_points_missing", missing},
                 {"frames_without_face", opt.detects() ? nlohmann::json(lost) : nlohmann::json()},
                 {"frames_per_second", frames.empty() ? 0.0 : 1000.0 * frames.size() / ms_total},
                 {"ms", {{"neutral", tracker.ms_neutral()}, {"load", load}, {"detect", detect}, {"align", align}, {"fit", fit},
                         {"transfer", transfer}, {"write", write}, {"total", ms_total}}}};
  return j.dump(1) + "\n";
}

}  // namespace mimic
