// io: reading and writing files, one file per format.
// This file: OBJ, read in one pass.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>

#include "mimic/io/mesh_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string_view>

#include "mimic/core/error.hpp"
#include "io/reading.hpp"

namespace mimic::io_detail {

// An OBJ file in one pass over the file in memory: v and f lines are read, every other keyword
// (vt, vn, groups, smoothing, materials, free-form lines mimic has no use for) is skipped.
// OpenMesh's reader takes about 60 ms on a face of 9.4k vertices, reading the file twice line
// by line through streams, and it asserts (aborts) on a face whose vertices did not parse, which
// fuzz_mesh found twice (tests/regress/mesh/obj_garbage_vertex, obj_face_keyword_vtab): so it
// is never called on an OBJ. Faces go through OpenMesh's importer, as its reader does, so
// invalid and non-manifold faces fare the same. A v or f line that is not numbers, or a keyword
// that is not a printable word, is an error naming the line.
void read_obj(const std::string& path, TriMesh& m) {
  require_size(path);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) input_error(path, "could not be read");
  OpenMesh::IO::ImporterT<TriMesh> importer(m);
  std::vector<TriMesh::VertexHandle> face;
  long line = 0;
  auto bad = [&](const std::string& what) { input_error(path, "line " + std::to_string(line) + ": " + what); };
  const char* p = text.data();
  const char* const end = p + text.size();
  // What a stream's >> skips, as OpenMesh's reader and other tools split an OBJ line.
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    ++line;
    while (p < eol && blank(*p)) ++p;
    const char* word = p;
    while (p < eol && !blank(*p)) ++p;
    const std::string_view key(word, static_cast<size_t>(p - word));
    if (key == "v") {
      double x[3];
      for (double& c : x) {
        while (p < eol && blank(*p)) ++p;
        const auto r = std::from_chars(p, eol, c);
        if (r.ec != std::errc()) bad("a vertex needs three numbers 'v x y z'");
        p = r.ptr;
      }
      if (static_cast<long>(m.n_vertices()) >= kMaxVertices)
        input_error(path, "more than " + std::to_string(kMaxVertices) + " vertices; mimic reads at most that many");
      importer.add_vertex(OpenMesh::Vec3d(x[0], x[1], x[2]));  // colours after x y z: ignored
    } else if (key == "f") {
      face.clear();
      const long nv = static_cast<long>(m.n_vertices());
      while (true) {
        while (p < eol && blank(*p)) ++p;
        if (p == eol) break;
        long i = 0;
        const auto r = std::from_chars(p, eol, i);
        if (r.ec != std::errc() || i == 0) bad("a face's vertices are numbered from 1 ('f 1 2 3')");
        p = r.ptr;
        while (p < eol && !blank(*p)) ++p;  // "/vt/vn"
        const long v = i > 0 ? i - 1 : nv + i;  // negative: from the end
        if (v < 0 || v >= nv)
          bad("a face names vertex " + std::to_string(i) + ", and only " + std::to_string(nv) +
              " are defined before it");
        face.emplace_back(static_cast<int>(v));
      }
      if (face.size() < 3) bad("a face needs at least 3 vertices");
      if (static_cast<long>(m.n_faces()) >= kMaxFaces)
        input_error(path, "more than " + std::to_string(kMaxFaces) + " faces; mimic reads at most that many");
      // OpenMesh's importer drops a face that repeats a vertex, and splits one that would make
      // an edge or a vertex non-manifold off onto copies of its corners; either way F would not
      // be the surface the file describes, so say which line.
      for (size_t a = 0; a < face.size(); ++a)
        for (size_t b = a + 1; b < face.size(); ++b)
          if (face[a] == face[b]) bad("a face uses the same vertex twice (a degenerate face)");
      if (!importer.add_face(face).is_valid() || static_cast<long>(m.n_vertices()) != nv)
        bad("the face makes the mesh non-manifold: one of its edges already has two faces or runs "
            "the same way as its neighbour's (flipped orientation), or a corner would join two fans");
    } else if (!key.empty() && key[0] != '#' &&
               !std::all_of(key.begin(), key.end(), [](char c) { return c > ' ' && c < 127; })) {
      bad("not an OBJ line (a keyword with a byte that is not printable text; is the file binary?)");
    }
    p = eol + 1;
  }
}

}  // namespace mimic::io_detail
