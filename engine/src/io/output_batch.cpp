// io: reading and writing files, one file per format.
// This file: the all-or-nothing output batch.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "mimic/io/output_batch.hpp"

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
#include "mimic/io/mesh_file.hpp"
#include "io/reading.hpp"

namespace mimic {

using io_detail::quiet_openmesh;

namespace {
std::string temp_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (!dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) input_error(path, "cannot create the folder " + dir + ": " + ec.message());
  }
  return dir + ".tmp-" + base;  // keeps the extension, which OpenMesh picks the format from
}
}  // namespace

OutputBatch::~OutputBatch() {
  if (!committed_)
    for (const auto& f : files_) std::remove(f.first.c_str());
}

void OutputBatch::mesh(const std::string& path, const Mesh& topology, const Points& positions) {
  const std::string ext = extension(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".om")
    input_error(path, "unsupported output mesh format '" + ext + "' (use .obj, .ply, .off, .stl or .om)");
  if (ext == ".obj") {
    // Written here, in OpenMesh's layout (a count line, then v with 10 decimals and f lines),
    // without its copy of the mesh and its streams: 3 ms instead of about 35 on a face of 9.4k
    // vertices. And from the doubles themselves: OpenMesh's writer rounds them to float first.
    if (positions.rows() != topology.n_vertices()) throw std::invalid_argument("OutputBatch::mesh: one row per vertex");
    const Triangles f = topology.faces();
    std::string out = "# " + std::to_string(positions.rows()) + " vertices, " + std::to_string(f.rows()) + " faces\n";
    out.reserve(out.size() + 48 * static_cast<size_t>(positions.rows()) + 24 * static_cast<size_t>(f.rows()));
    char buf[32];
    auto put = [&](double x) {
      out += ' ';
      out.append(buf, std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed, 10).ptr);
    };
    for (long v = 0; v < positions.rows(); ++v) {
      out += 'v';
      for (int c = 0; c < 3; ++c) put(positions(v, c));
      out += '\n';
    }
    for (long t = 0; t < f.rows(); ++t) {
      out += 'f';
      for (int c = 0; c < 3; ++c) (out += ' ') += std::to_string(f(t, c) + 1);
      out += '\n';
    }
    text(path, out);
    return;
  }
  quiet_openmesh();
  TriMesh m = topology.openmesh();
  for (auto vh : m.vertices())
    m.set_point(vh, OpenMesh::Vec3d(positions(vh.idx(), 0), positions(vh.idx(), 1), positions(vh.idx(), 2)));
  const std::string tmp = temp_name(path);
  files_.emplace_back(tmp, path);
  OpenMesh::IO::Options opt;
  if (ext == ".ply" || ext == ".om") opt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(m, tmp, opt, 10)) input_error(path, "cannot write the mesh");
}

void OutputBatch::text(const std::string& path, const std::string& content) {
  const std::string tmp = temp_name(path);
  files_.emplace_back(tmp, path);
  std::ofstream out(tmp, std::ios::binary);
  out << content;
  if (!out) input_error(path, "cannot write the file");
}

std::string OutputBatch::file(const std::string& path) {
  files_.emplace_back(temp_name(path), path);
  return files_.back().first;
}

void OutputBatch::commit() {
  for (const auto& [tmp, path] : files_)
    if (std::rename(tmp.c_str(), path.c_str()) != 0) input_error(path, "cannot move the finished file into place");
  committed_ = true;
}

}  // namespace mimic
