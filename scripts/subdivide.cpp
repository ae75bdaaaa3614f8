// Loop subdivision (OpenMesh's) of meshes that share one topology, for the scaling benchmark
// (scripts/bench_scaling.sh): subdivide STEPS in.obj out.obj [in.obj out.obj ...].
// A subdivision step is linear in the positions with weights from the topology alone, so a
// ground truth subdivided with its reference stays the exact truth, and the original vertices
// keep their ids (new ones are appended), so base points given by vertex id stay valid.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include <cstdio>
#include <cstdlib>

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

int main(int argc, char** argv) {
  if (argc < 4 || argc % 2) {
    std::fprintf(stderr, "usage: subdivide STEPS in.obj out.obj [in.obj out.obj ...]\n");
    return 2;
  }
  const int steps = std::atoi(argv[1]);
  for (int a = 2; a + 1 < argc; a += 2) {
    Mesh m;
    OpenMesh::IO::Options opt;
    if (!OpenMesh::IO::read_mesh(m, argv[a], opt)) {
      std::fprintf(stderr, "subdivide: cannot read %s\n", argv[a]);
      return 2;
    }
    OpenMesh::Subdivider::Uniform::LoopT<Mesh, double> loop;
    loop.attach(m);
    loop(static_cast<size_t>(steps));
    loop.detach();
    if (!OpenMesh::IO::write_mesh(m, argv[a + 1], OpenMesh::IO::Options(), 10)) {
      std::fprintf(stderr, "subdivide: cannot write %s\n", argv[a + 1]);
      return 2;
    }
    std::printf("%s: %zu vertices, %zu triangles\n", argv[a + 1], m.n_vertices(), m.n_faces());
  }
  return 0;
}
