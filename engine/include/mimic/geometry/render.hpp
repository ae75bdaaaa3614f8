#pragma once
// geometry: the mesh facade, point index, target, base points, surface distance and crossings.
// This header: a mesh rendered to an image (a software z-buffer, orthographic), for a detector
// to find a face in, and each pixel's surface point, to put what it finds back on the mesh.
#include <cstddef>
#include <vector>

#include "mimic/geometry/mesh.hpp"
#include "mimic/core/image.hpp"

namespace mimic {

// An orthographic camera. Pixel (u, v), centres at integers, sees the world point
//   centre + (u - (width - 1) / 2) / scale * right + (v - (height - 1) / 2) / scale * down
// and looks along forward = right x down (so right, down, forward is right-handed, like a
// camera's x, y, z). `right` and `down` are unit and orthogonal; `scale` is pixels per world unit.
struct OrthoView {
  Vec3 centre = Vec3::Zero();
  Vec3 right = Vec3::UnitX(), down = -Vec3::UnitY();  // default: the faces' front (+z toward the viewer)
  double scale = 1.0;
  int width = 0, height = 0;
  Vec3 forward() const { return right.cross(down); }
  // The image point (u, v) of a world point, and its depth along forward from the centre.
  Eigen::Vector3d project(const Vec3& x) const;
};

struct MeshRender {
  OrthoView view;
  // shade() of each visible point (1 to 255 on the mesh), 0 where no triangle: width x height.
  GreyImage image;
  std::vector<int> triangle;  // per pixel (v * width + u): the visible triangle's id, -1 where none
  std::vector<double> depth;  // per pixel: its depth along forward from the centre, world units
  bool covered(int u, int v) const;
  // The surface point seen at pixel (u, v) (world units); NaN where no triangle.
  Vec3 surface_point(int u, int v) const;
};

// How bright a surface of unit `normal` looks, in [0, 1], seen along the unit `forward` with
// `down` (unit, orthogonal to it) down in the image: Lambertian, a tenth ambient, the light 30
// degrees above the view direction, as the faces in the photographs a detector learned from are
// lit. Lit from the camera, a face's eye sockets, nostrils and the line between its lips are as
// bright as its cheeks. The normal is turned to face the viewer (a winding may go either way).
// render_mesh and depth_shading both shade so.
double shade(const Vec3& normal, const Vec3& forward, const Vec3& down);

// `mesh` (its current positions) seen by `view`: every triangle, nearest wins.
MeshRender render_mesh(const Mesh& mesh, const OrthoView& view);

// A view along -`front` (the camera on the `front` side of the mesh, looking back at it), with
// `up` (made orthogonal to front) up in the image, centred on the mesh's projection, scaled so
// that it fills `fill` of the image's width and height: width x height pixels.
OrthoView view_of(const Points& points, const Vec3& front, const Vec3& up, int width, int height, double fill = 0.8);

}  // namespace mimic
