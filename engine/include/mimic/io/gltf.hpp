#pragma once
// io: reading and writing files, one file per format.
// A performance as an animated glTF 2.0 binary (.glb): F's mesh, one morph target per frame
// (that frame's positions minus F's), and an animation whose weights track shows frame k alone
// at time k / fps, linearly blended in between. Blender, three.js and other glTF players play it.
//
// Frames are streamed to a temporary file beside the output as they come, so memory stays flat
// in the number of frames; write() assembles the .glb into an OutputBatch, and the temporary
// file goes with the writer. tinygltf builds and serialises the glTF document;
// the binary chunk is copied from the temporary file, which a whole-model writer would hold in memory.
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"
#include "mimic/io/output_batch.hpp"
#include "mimic/geometry/mesh.hpp"

namespace mimic {

class GlbAnimationWriter {
 public:
  // `fps` > 0: frames per second of the animation.
  GlbAnimationWriter(std::string path, const Mesh& F, double fps);
  ~GlbAnimationWriter();
  GlbAnimationWriter(const GlbAnimationWriter&) = delete;
  GlbAnimationWriter& operator=(const GlbAnimationWriter&) = delete;

  // Appends one frame: #V by 3 positions of F's topology.
  void add_frame(const Points& positions);
  int frames() const { return static_cast<int>(bounds_.size()); }
  // Adds the .glb to `batch` (it appears when the batch commits); needs at least one frame.
  void write(OutputBatch& batch);

 private:
  std::string path_, tmp_;
  Points base_;                     // F's positions
  Triangles faces_;
  Points normals_;                  // F's vertex normals
  double fps_;
  std::FILE* stream_ = nullptr;     // the morph targets so far, float32 xyz per vertex
  std::vector<std::array<float, 6>> bounds_;  // per frame: min and max of its offsets
};

// What GlbAnimationWriter wrote, read back through tinygltf: F's positions and triangles, each
// frame's positions (base + its morph target) and the frame rate. InputError names the file
// when it is not such an animation.
struct GlbAnimation {
  Points base;
  Triangles faces;
  std::vector<Points> frames;
  double fps = 0;
};
GlbAnimation read_glb_animation(const std::string& path);

}  // namespace mimic
