// io: reading and writing files, one file per format.
// This file: meshes, clouds and point sets, whatever their format.
#include <OpenMesh/Core/IO/MeshIO.hh>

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

namespace mimic {

namespace {

using namespace io_detail;

// OpenMesh's PLY, OFF and OM readers reserve what the header claims before reading the data.
// Returns the faces the header claims (-1 where it says nothing: STL, OM).
long long check_header_counts(const std::string& path, const std::string& ext) {
  if (ext == ".ply") return check_ply_header(path);
  if (ext == ".off") return check_off_header(path);
  if (ext == ".om") {
    std::ifstream in(path, std::ios::binary);
    const long long bytes = file_bytes(path);
    unsigned char h[16];
    if (!in.read(reinterpret_cast<char*>(h), sizeof h) || h[0] != 'O' || h[1] != 'M') return -1;
    auto u32 = [&](int at) { return static_cast<long long>(h[at] | h[at + 1] << 8 | h[at + 2] << 16) | static_cast<long long>(h[at + 3]) << 24; };
    // Little-endian as written on every host mimic runs on; a vertex's position alone is 12 bytes.
    require_count(path, "vertices", u32(4), kMaxVertices, 12, bytes);
    require_count(path, "faces", u32(8), kMaxFaces, 1, bytes);
  }
  return -1;
}

// F is deformed as one surface, and its Laplacian, normals and crossing tests assume every
// vertex is a corner of some triangle, no two vertices coincide and every triangle has an area.
// OpenMesh's readers accept all three quietly (and split a non-manifold face off onto copies of
// its corners, which then coincide), so they are refused here, naming the first one.
void check_surface(const std::string& path, const TriMesh& m) {
  for (auto vh : m.vertices())
    if (m.is_isolated(vh))
      input_error(path, "vertex " + std::to_string(vh.idx()) + " is in no face (an isolated vertex)");
  std::vector<int> order(m.n_vertices());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto at = [&](int i) {
    const auto& p = m.point(TriMesh::VertexHandle(i));
    return std::array<double, 3>{p[0], p[1], p[2]};
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return at(a) < at(b) || (at(a) == at(b) && a < b); });
  for (size_t i = 1; i < order.size(); ++i)
    if (at(order[i]) == at(order[i - 1]))
      input_error(path, "vertices " + std::to_string(order[i - 1]) + " and " + std::to_string(order[i]) +
                            " are at the same place (a duplicate vertex, or a face split off at a non-manifold "
                            "edge); weld them or remove one");
  for (auto fh : m.faces()) {
    std::vector<OpenMesh::Vec3d> c;
    std::string ids;
    for (auto vh : m.fv_range(fh)) {
      const auto& p = m.point(vh);
      c.emplace_back(p[0], p[1], p[2]);
      ids += (ids.empty() ? "" : ", ") + std::to_string(vh.idx());
    }
    const double longest = std::max({(c[1] - c[0]).sqrnorm(), (c[2] - c[1]).sqrnorm(), (c[0] - c[2]).sqrnorm()});
    // Relative to its longest edge, so the test means the same in metres and in millimetres.
    if (((c[1] - c[0]) % (c[2] - c[0])).norm() <= 1e-12 * longest)
      input_error(path, "face " + std::to_string(fh.idx()) + " (vertices " + ids +
                            ") has zero area: its corners lie on one line (a degenerate face)");
  }
}

Mesh load_openmesh(const std::string& path, bool allow_no_faces) {
  require_file(path);
  const std::string ext = extension(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".om")
    input_error(path, "unsupported mesh format '" + ext + "' (use .obj, .ply, .off, .stl or .om)");
  quiet_openmesh();
  TriMesh m;
  OpenMesh::IO::Options opt;
  if (ext == ".obj") {
    read_obj(path, m);
  } else {
    const long long claimed = check_header_counts(path, ext);  // OpenMesh's readers reserve what a header claims
    if (!OpenMesh::IO::read_mesh(m, path, opt)) input_error(path, "not a readable mesh");
    // OpenMesh drops a face that repeats a vertex or names one that does not exist, quietly
    // (a polygon becomes several triangles, so only fewer is a loss).
    if (!allow_no_faces && claimed >= 0 && static_cast<long long>(m.n_faces()) < claimed)
      input_error(path, "the header claims " + std::to_string(claimed) + " faces and only " +
                            std::to_string(m.n_faces()) +
                            " could be read (a face uses a vertex twice or one that does not exist)");
  }
  if (static_cast<long>(m.n_vertices()) > kMaxVertices || static_cast<long>(m.n_faces()) > kMaxFaces)
    input_error(path, "more than " + std::to_string(kMaxVertices) + " vertices or " + std::to_string(kMaxFaces) +
                          " faces; mimic reads at most that many");
  if (m.n_vertices() == 0) input_error(path, "the mesh has no vertices");
  if (!allow_no_faces && m.n_faces() == 0) input_error(path, "the mesh has no triangles");
  for (auto vh : m.vertices()) {
    const auto& p = m.point(vh);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      input_error(path, "vertex " + std::to_string(vh.idx()) + " has a non-finite coordinate");
  }
  if (!allow_no_faces) check_surface(path, m);
  return Mesh(std::move(m));
}

void read_xyz_cloud(const std::string& path, Target& T) {
  require_size(path);
  std::ifstream in(path);
  std::vector<double> p, n;
  std::string line;
  int lineno = 0, cols = -1;
  while (std::getline(in, line)) {
    ++lineno;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    // Word by word with strtod, which reads "nan" and "inf" (read_target then names the point):
    // a stream's >> stops at the first word it cannot read, so a line "nan 0 0" was skipped.
    std::istringstream ls(line);
    std::vector<double> v;
    for (std::string word; ls >> word;) {
      char* end = nullptr;
      v.push_back(std::strtod(word.c_str(), &end));
      if (*end != '\0')
        input_error(path, "line " + std::to_string(lineno) + ": '" + word + "' is not a number");
    }
    if (v.empty()) continue;
    if (v.size() != 3 && v.size() != 6)
      input_error(path, "line " + std::to_string(lineno) + ": expected 'x y z' or 'x y z nx ny nz'");
    if (cols < 0) cols = int(v.size());
    if (int(v.size()) != cols) input_error(path, "line " + std::to_string(lineno) + ": column count changes");
    if (static_cast<long>(p.size() / 3) >= kMaxVertices)
      input_error(path, "more than " + std::to_string(kMaxVertices) + " points; mimic reads at most that many");
    p.insert(p.end(), v.begin(), v.begin() + 3);
    if (cols == 6) n.insert(n.end(), v.begin() + 3, v.end());
  }
  T.points = Eigen::Map<Points>(p.data(), long(p.size() / 3), 3);
  if (cols == 6) {
    T.normals = Eigen::Map<Points>(n.data(), long(n.size() / 3), 3);
    T.normals.rowwise().normalize();
  }
}

}  // namespace

Mesh read_mesh(const std::string& path) { return load_openmesh(path, false); }

Target read_target(const std::string& path) {
  require_file(path);
  Target T;
  T.source = path;
  const std::string ext = extension(path);
  bool cloud = false;
  if (ext == ".ply") cloud = read_ply_cloud(path, T);
  else if (ext == ".xyz" || ext == ".txt" || ext == ".pts") {
    read_xyz_cloud(path, T);
    cloud = true;
  }
  if (!cloud) {
    const Mesh m = load_openmesh(path, true);
    T.points = m.positions();
    if (m.n_faces() > 0) {
      T.normals.resize(m.n_vertices(), 3);
      for (int v = 0; v < m.n_vertices(); ++v) T.normals.row(v) = m.normal(v).transpose();
    }
  }
  if (T.size() == 0) input_error(path, "the target has no points");
  for (int j = 0; j < T.size(); ++j)
    if (!T.points.row(j).allFinite()) input_error(path, "point " + std::to_string(j) + " has a non-finite coordinate");
  if (T.normals.rows() != T.points.rows() || !T.normals.allFinite()) T.estimate_normals();
  return T;
}

Points read_points(const std::string& path) {
  if (extension(path) != ".ply") return read_target(path).points;
  require_file(path);
  Target T;
  if (!read_ply_cloud(path, T)) return read_mesh(path).positions();
  for (int j = 0; j < T.size(); ++j)
    if (!T.points.row(j).allFinite()) input_error(path, "point " + std::to_string(j) + " has a non-finite coordinate");
  return T.points;
}

}  // namespace mimic
