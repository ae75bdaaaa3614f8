#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// One transfer from files to files: load F, T and the base points, align T to F, run the
// scheduler, write R and its companions. The CLI's `transfer` and `bench` both run through here.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/fit/align.hpp"
#include "mimic/depth/change.hpp"
#include "mimic/depth/depth.hpp"
#include "mimic/depth/depth_flow.hpp"
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/strategy/registry.hpp"
#include "mimic/fit/plan.hpp"
#include "mimic/fit/scheduler.hpp"

namespace mimic {

// Base points on the parts of a face that expressions leave in place: the nose and the eye
// corners (the canthi sit on bone), by name.
inline constexpr const char* kStableBasePoints = "nose*,*eye*corner*";

// The usable base points an alignment uses, per JobOptions::align_points; `robust` tells
// whether to fit them robustly (all points, some of which the expression moved) or by least
// squares. May return fewer than 3.
std::vector<int> alignment_base_ids(const BasePoints& base, const std::string& spec, bool& robust);

struct JobOptions {
  std::string reference;       // F: a mesh file
  std::string target;          // T: a cloud, a mesh, or a depth PNG (then `camera` is needed)
  std::string camera;          // camera.json, for depth PNG targets and pixel base points
  std::string base_reference;  // r'_l
  std::string base_target;     // r_l (3D in T's frame, or pixels "u v" with a depth target)
  // With base_target empty or "detect" (detects()), the target's base points are detected in a
  // depth target: on `image`, an intensity image registered to the depth (the same size), or
  // without one on a shading of the depth, by the detector load_inputs is given.
  std::string image;
  StrategySpec detector{"dlib68", {}};
  DepthOptions depth;
  // none | rigid | similarity. Rigid by default: a depth camera measures true size, and a similarity
  // would scale B to A's size, fitting R to a face that does not exist.
  std::string align = "rigid";
  int icp = 0;  // rigid ICP rounds refining the alignment on the surface (0: none)
  // Which base points the alignment uses (BasePoints::select). "auto": the rigid part of a
  // face, kStableBasePoints, when at least 4 of them are usable, fitted by least squares;
  // otherwise all of them, robustly. The mouth, lids and brows move with the expression, and
  // A's and B's faces differ everywhere by a few mm, so a robust fit over all points picks
  // whichever subset happens to agree, often a moved one: on the shared cases that put B's
  // head 5-17 mm off its true pose, against 2-6 mm from the nose and the eye corners.
  std::string align_points = "auto";
  PipelineSpec pipeline;
  // The neutral fit's deformation, where it is not the pipeline's (an empty name). R0 has to
  // find B's own face, which its depth shows in full and with no motion yet to keep apart from
  // the noise; R1 only follows what changed since (neutral_pipeline()).
  StrategySpec neutral_deformation;
  SchedulerOptions schedule;
  // Optional: B without the expression, in any head pose, with its own base points. Then F is
  // fitted to both (R0, R1) and `transfer` puts R0 -> R1 onto F.
  std::string target_neutral, base_target_neutral, camera_neutral;  // camera: `camera` if empty
  std::string image_neutral;  // `image` of the neutral view
  StrategySpec transfer{"displacement", {}};
  bool track = true;  // the expression fit deforms R0, its start and rest shape (else F)
  int neutral_icp = 30;  // rounds of ICP aligning the expression view onto the neutral (0: base points only)
  // Rounds of untangle on the transferred result before the guard holds back, toward F, what
  // still crosses (0: hold back only, which tears touching lips apart; docs/two-fits.md, "Contacts, then the guard").
  int untangle_rounds = 100;
  // With a neutral target, the skin's slide along itself from B's two views (SkinSlide), added
  // to the transfer: nodes `flow_spacing` edges of schedule.edge_unit apart (0: off), each
  // pulled toward the fits' motion with `flow_prior` of its points' weight, `flow_rounds`
  // point-to-plane rounds. Nodes 4 edges apart (about 13 mm on a face) see a patch some 5 cm
  // across, the size of the chin or a brow; a weak prior lets the depth decide wherever the
  // patch is curved at all. A fit sees only the motion across the skin: along it, a brow that
  // rises or a jaw that drops under its skin come from the base points alone (docs/two-fits.md).
  double flow_spacing = 4;
  double flow_prior = 0.002;
  int flow_rounds = 30;
  int flow_samples = 12000;  // points of the neutral view the flow fits (DepthFlowOptions::max_samples)
  // With a neutral target, the transfer (and its slide) kept only where B's depth moved
  // (change_gate; off while gate.still is 0).
  ChangeGateOptions gate;

  bool has_neutral() const { return !target_neutral.empty(); }
  bool detects() const { return base_target.empty() || base_target == "detect"; }
  // No --base-ref (or the word `detect`): A's base points found on F as `mimic landmarks` finds them.
  bool detects_reference() const { return base_reference.empty() || base_reference == "detect"; }
  // The pipeline of the neutral fit R0: `pipeline` with neutral_deformation, if any.
  PipelineSpec neutral_pipeline() const;
  // These options with the neutral target in the target's place.
  JobOptions neutral_view() const;
};

// The target's base points as a detector found them (JobOptions::detects()).
struct BaseDetection {
  std::string on;           // the image they were found in: a file, or "shading of <depth file>"
  std::string detector;     // its spec
  Eigen::MatrixX2d pixels;  // #L by 2, (u, v); NaN rows: not found
  PixelBox face;            // the face found; given to read_view, where to look first (a video's last)
  double score = 0.0;
  double ms = 0.0;          // the shading (if any) and the detector
  bool found = false;
  bool missing_ok = false;  // given to read_view: no face found leaves the points missing, not an error
  std::vector<int> merged;  // the points merge_unmoved_detections made one with the neutral view's
};

// Loaded, validated and aligned inputs: T and the base points' r_l are in F's frame.
struct Inputs {
  Mesh F;
  Target T;
  BasePoints base;
  AlignmentReport alignment;
  std::vector<std::string> warnings;
  std::optional<BaseDetection> detection;  // where the target's base points were detected
  std::string reference_detected;  // where F's were: their file's text (reference_base_text), else empty
  double ms_load = 0.0, ms_align = 0.0;
  double ms_reference_base = 0.0;  // of ms_load: reading F's base points, or finding them on F
};

// With `reference`, inputs loaded from the same opt.reference and opt.base_reference: F and its
// base points are taken from there instead of read again (a neutral view and an expression).
// `detector`: where opt.detects(), the detector to find the target's base points with (not
// owned; make it with registry.detector.create(opt.detector)).
// `reference_detector`: where opt.detects_reference(), the detector to find F's with (make it
// with kMeshLandmarksDetector).
Inputs load_inputs(const JobOptions& opt, const Inputs* reference = nullptr, Detector* detector = nullptr,
                   Detector* reference_detector = nullptr);
// The target side of load_inputs: T from opt.target (in its own frame) and the target base
// points from opt.base_target into `base`, whose reference side is already read. Pixel base
// points are looked up in the depth image. Does not validate the pairing. Where opt.detects(),
// the pixels come from `detector`, and `detection` (if given) is told what it found; no face
// found is an InputError naming the image.
void read_view(const JobOptions& opt, Target& T, BasePoints& base, Detector* detector = nullptr,
               BaseDetection* detection = nullptr);
// Re-aligns the expression inputs onto the neutral ones, since both views show B: from the
// base points both have (chosen as `opt.align_points` says), then by `opt.neutral_icp` rounds
// of trimmed point-to-plane ICP of the expression surface onto the neutral one, which the
// expression changes only in part. (Aligning each view to A alone cannot tell expression from
// identity.) The result maps the expression view into F's frame through the neutral one.
void align_to_neutral(Inputs& expression, const Inputs& neutral, const JobOptions& opt);
// After align_to_neutral, where a detector found both views' base points: a point that lies
// where B's surface did not move between the views (each view's point within a point spacing of
// the other view's surface, and the two within 10 spacings of each other) is one point of B's
// skin seen twice, and both views get the mean of the two. A detector's error differs from view
// to view, and R1 - R0 would carry the difference onto A where B did not move; the mean also
// halves its variance. The merged points' ids go to both detections' `merged`.
void merge_unmoved_detections(Inputs& expression, Inputs& neutral);

struct JobResult {
  TransferResult fit;                          // F fitted to T: R1
  std::unique_ptr<TransferResult> neutral_fit;  // F fitted to the neutral target: R0, if given
  Points positions;                            // R: R1, or the transfer of R0 -> R1 onto F
  double ms_transfer = 0.0, ms_total = 0.0;  // the transfer's time includes its guard
  int transfer_untangled = 0;                 // vertices untangle moved with a part they touch
  int slide_nodes = 0;                        // the skin slide's DepthFlow nodes (0: off)
  double gate_mean = 1.0;                     // the change gate's mean weight over F (1: off)
  int transfer_held_back = 0;                 // vertices the guard then kept from the full transfer
  bool cancelled() const { return fit.cancelled || (neutral_fit && neutral_fit->cancelled); }
};

// B's neutral view as a surface to align or slide onto: its points and borders, with normals
// over 40 neighbours facing the camera (at the alignment's translation, in F's frame).
Target neutral_surface(const Inputs& neutral);

// The skin's slide of `opt` (flow_spacing, flow_prior, flow_rounds; empty with flow_spacing 0)
// over R0, the neutral fit of `neutral` (its F and base points), at the unit edge and D of that
// fit (`lengths`). `surface`: neutral's neutral_surface where the caller has it; made here (only
// when the slide is on, and only if the neutral view is not a denoised depth image, whose own
// normals then serve) where it is null.
SkinSlide skin_slide(const JobOptions& opt, const FitLengths& lengths, const Inputs& neutral,
                     const Points& R0, const Target* surface = nullptr);

// A job's options resolved once, before any file is read: its fits' strategies built (an
// unknown name or parameter fails here) and the schedule they run. What the options count in
// edges is resolved per fit, once its surface is known (fit_lengths).
struct JobPlan {
  SchedulerOptions schedule;               // the fits'; with two fits without the guard, which watches R
  std::unique_ptr<Scheduler> fit;          // onto T: R1
  std::unique_ptr<Scheduler> neutral_fit;  // onto the neutral view: R0 (two fits only)
  std::unique_ptr<Transfer> transfer;      // R0 -> R1 onto F (two fits only)
};
JobPlan make_plan(const Registry& registry, const JobOptions& opt);

// Runs the fit(s) and the transfer. `neutral` is needed exactly when opt.has_neutral().
// `before_fit` (optional) is told "neutral" or "expression" before each fit starts.
JobResult run_job(const Registry& registry, const JobOptions& opt, const Inputs& in, const Inputs* neutral,
                  Observer* observer = nullptr, const std::function<void(const char*)>& before_fit = {});

// Adds R (`out`, its extension picks the format) and, beside it, <stem>.correspondence.csv,
// <stem>.displacement.csv and <stem>.report.json to `batch`; with a neutral target also the two
// fits, <stem>.fit_neutral<ext> and <stem>.fit_expression<ext>.
void add_outputs(OutputBatch& batch, const std::string& out, const JobOptions& opt, const Inputs& in,
                 const Inputs* neutral, const JobResult& result);

// "0, 1, 8-24, 31": ascending ids with runs folded, as the slides list them.
std::string format_ranges(const std::vector<int>& ids);

}  // namespace mimic
