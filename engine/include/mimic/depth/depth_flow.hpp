#pragma once
// depth: from a depth camera's images to targets, denoised, and the skin's motion between them.
// B's skin motion from the neutral view to a frame, at a coarse scale, from the depth alone.
// A fit of A's mesh by closest point and point-to-plane sees only the motion across the skin;
// along it, what a frame shows of a brow raise or a jaw that opens comes from the base points,
// spread by the Laplacian. Yet a patch of B's own neutral surface a centimetre across is curved
// (the brow ridge, the chin, the folds beside the nose and mouth), and its translation that
// puts it onto the frame's depth is then known along the skin as well. Both views are of the
// same person, so there is no identity gap to mistake for motion.
#include <vector>

#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic {

struct DepthFlowOptions {
  double spacing = 0;  // between nodes, world units (> 0)
  int rounds = 3;      // point-to-plane rounds a frame
  // Each node's pull toward the fit's motion, as a fraction of its points' weight: in a
  // direction where its patch's normals vary by less than about sqrt(prior) radians, the fit's
  // motion stands; where they vary more, the depth's.
  double prior = 0.05;
  int max_samples = 6000;  // points of the neutral view used, spread over it
};

class DepthFlow {
 public:
  DepthFlow() = default;
  // `R0`: the neutral fit (on `neutral`, both in F's frame); nodes are spread over those of its
  // vertices that the neutral view sees within `reach`.
  DepthFlow(const Points& R0, const Target& neutral, double reach, DepthFlowOptions options);
  bool empty() const { return nodes_.empty(); }
  int nodes() const { return static_cast<int>(nodes_.size()); }

  // The correction to a frame's fit `R1` (a deformed R0) per vertex: each node's patch of the
  // neutral view starts at the fit's motion at the node and is moved, by translations fitted
  // point-to-plane onto `T` (the frame, F's frame), as far as its prior allows; the change is
  // spread to R0's vertices. Only its part along the skin (across R1's `normals`) is returned,
  // since the fit already follows the depth across it, at a finer scale than a node's.
  Points correction(const Points& R1, const Points& normals, const Target& T) const;

 private:
  struct Weights {  // per point, its nodes and normalised weights
    std::vector<int> start;  // into node/w, one more than points
    std::vector<int> node;
    std::vector<double> w;
  };
  static Weights weigh(const Points& X, const Points& nodes, double sigma);
  DepthFlowOptions opt_;
  double reach_ = 0;
  double robust_ = 0;  // the Cauchy scale of a sample's distance to its nearest point: 2 of the view's pixel spacings
  std::vector<int> nodes_;  // R0's vertex ids
  Points R0_, samples_, sample_normals_;
  Weights at_samples_, at_vertices_;
  std::vector<double> mass_;  // per node, the sum of its samples' weights
};

// DepthFlow put to use: R1's slide along the skin as offsets on F's vertices (#V by 3), low-passed
// over F at the node spacing (the nodes already set its scale, finer than the transfer's
// low-pass). A still's two fits add it to their transfer once; a video's frames add theirs,
// low-passed over time too.
class SkinSlide {
 public:
  SkinSlide() = default;
  // F: the reference; R0: the neutral fit (#V by 3, F's frame); neutral: B's neutral view in F's
  // frame, with normals that see through its noise (Target::renormalised); reach: as DepthFlow's,
  // world units.
  SkinSlide(const Mesh& F, const Points& R0, const Target& neutral, double reach, const DepthFlowOptions& options);
  bool empty() const { return flow_.empty(); }
  int nodes() const { return flow_.nodes(); }
  // R1: a fit of T deforming R0 (#V by 3); T: the expression's view, in F's frame.
  Points offsets(const Points& R1, const Target& T) const;

 private:
  DepthFlow flow_;
  Points normals_;  // R0's vertex normals: the slide is only what lies across them
  LowPass low_pass_;
};

}  // namespace mimic
