#pragma once
// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// This header: base-point detectors, the fourth family. A detector finds the 32 base points in
// an image of a face (an intensity image registered to the depth, or a shading made from the
// depth alone), as pixels; mimic looks them up in the depth. See plugins/detectors/.
#include <array>
#include <string>
#include <vector>

#include "mimic/core/image.hpp"
#include "mimic/core/types.hpp"

namespace mimic {

// mimic's 32 base points, in their order: points of the 68-point iBUG / Multi-PIE markup (the
// one dlib's predictor gives), 0-based: l = 0-11 are iBUG 36-47 (the eyes), 12-19 are 28-35
// (the nose), 20-31 are 48-59 (the outer lips). The shared cases' A_landmarks.txt name them so.
inline constexpr int kBasePointCount = 32;
const std::array<const char*, kBasePointCount>& base_point_names();
inline constexpr int ibug_index(int l) { return l < 12 ? 36 + l : l < 20 ? 28 + (l - 12) : 48 + (l - 20); }

struct Detection {
  // #32 by 2, mimic's order (base_point_names): (u, v), pixel centres at integers; every row
  // NaN when no face was found.
  Eigen::MatrixX2d pixels;
  PixelBox face;       // the face the points were fitted in
  double score = 0.0;  // the face detector's confidence, detector-specific
  bool found = false;
  // Other fits of the points (each #32 by 2), from boxes about the face's: a predictor that
  // starts from a box a little off can land a whole contour off, and the caller, who knows the
  // depth and F's base points, picks the one whose 3D shape is most like a face's. Only when
  // asked for (detect's `alternatives`), and then possibly none.
  std::vector<Eigen::MatrixX2d> alternatives;
};

class Detector {
 public:
  virtual ~Detector() = default;
  // The base points in `image`. With a non-empty `near` (a video's last face), looks there
  // first and searches the whole image only if that fails. With `alternatives`, also other
  // fits to choose from (Detection::alternatives); each costs another run of the shape fit
  // (dlib68: 8 more for every face found), so `mimic landmarks`, on its 67 views of A, does
  // not ask. Not finding a face is a result (found = false), not an error.
  virtual Detection detect(const GreyImage& image, const PixelBox& near = {}, bool alternatives = false) = 0;
};

}  // namespace mimic
