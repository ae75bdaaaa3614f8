#pragma once
// fit: one expression fitted onto F: alignment, the plan, the scheduler, guard and untangle, the job.
// This header: A's base points found on the mesh itself (`mimic landmarks`): A rendered from
// the views a face could look along, a detector run on each, the best face kept, its points
// put back on A's surface.
#include <string>
#include <vector>

#include "mimic/geometry/render.hpp"
#include "mimic/strategy/detector.hpp"

namespace mimic {

// The detector spec mesh landmarks are found with by default: dlib's face search on the renders
// as they are (upsampled, it took a view of c01's A that mirrored the eyes: 34 mm off).
inline constexpr const char* kMeshLandmarksDetector = "dlib68:upsample=0";

struct MeshLandmarks {
  bool found = false;
  double score = 0.0;      // the detector's score in the final view
  int views_tried = 0;     // renders the search ran the detector on
  MeshRender render;       // the final view (the face about 60% of its height)
  Eigen::MatrixX2d pixels; // #32 by 2, mimic's order: the detected points in `render`
  std::vector<int> vertex; // #32: the mesh vertex nearest each point's surface point, -1 where none
  Points surface;          // #32 by 3: the surface point under each pixel (NaN where none)
  Points points;           // #32 by 3: the vertices' positions (NaN where none)
};

// The 32 base points of the face `mesh` shows, found by `detector` on renders of it. The front
// is searched along the world axes and the points' principal axes, each with four ups, on
// small renders (`search` pixels square); the best-scoring view is refined (small turns) and
// rendered again at `size` pixels high (4:3), the face filling about 60% of it, and the points
// are the mean over a few renders of it, shifted and scaled a little. found = false if no view
// shows a face. With a `front` (not zero), that view, `up` up, is kept as it is (a depth
// camera's surface: the face looks at the camera), and the axes are searched only if it shows
// no face.
MeshLandmarks find_mesh_landmarks(const Mesh& mesh, Detector& detector, int size = 480, int search = 320,
                                  const Vec3& front = Vec3::Zero(), const Vec3& up = Vec3::Zero());

}  // namespace mimic
