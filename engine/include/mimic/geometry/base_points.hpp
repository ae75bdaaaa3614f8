#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// The base points: L pairs (r'_l on the reference, r_l on the target), matched by order.
#include <string>
#include <vector>

#include "mimic/geometry/mesh.hpp"

namespace mimic {

struct BasePoints {
  // Reference side r'_l: a vertex id of F (moves with R) or -1 for a fixed anchor point.
  std::vector<int> ref_vertex;
  Points ref_anchor;  // #L by 3: the anchor where ref_vertex[l] == -1, F's vertex otherwise
  Points target;      // #L by 3: r_l in the reference frame once aligned; NaN rows are missing
  std::vector<std::string> names;  // may be empty strings

  int size() const { return static_cast<int>(ref_vertex.size()); }
  bool usable(int l) const;             // both sides known
  std::vector<int> usable_ids() const;  // the l that are usable, ascending
  // The usable l that `spec` names: "all", or a comma list of ids and name patterns with
  // shell wildcards ("nose*,*eye*corner*,3"). Ascending; may be empty.
  std::vector<int> select(const std::string& spec) const;
  // r'_l on the current shape R.
  Vec3 ref_position(const Mesh& R, int l) const;

  // Checks the pairing: equal counts, at least 3 usable pairs that are not collinear.
  // Throws InputError naming `ref_file` / `target_file`. Missing pairs are reported in `warnings`.
  void validate(const std::string& ref_file, const std::string& target_file,
                std::vector<std::string>* warnings) const;
  // The usable target base points' RMS spread about their centroid over the reference's: about
  // 1 for two faces in one unit, 1000 for a mesh in millimetres and a target in metres.
  double spread_ratio() const;
  // The RMS distance of the reference side's points (every l, usable or not: the target's gaps
  // must not change it) from their centroid, in F's units; a face's size, whatever F's density.
  double ref_spread() const;
  // For a rigid alignment (or none), which keeps T's scale: throws InputError naming both files
  // when spread_ratio() is beyond 3 either way. Call after validate().
  void check_scale(const std::string& ref_file, const std::string& target_file) const;
};

}  // namespace mimic
