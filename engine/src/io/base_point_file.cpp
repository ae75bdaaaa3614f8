// io: reading and writing files, one file per format. This file: base-point files.
#include "mimic/io/base_point_file.hpp"
#include "mimic/io/mesh_file.hpp"  // the readers' limits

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

using io_detail::require_file;

namespace {

std::vector<std::vector<std::string>> read_rows(const std::string& path) {
  require_file(path);
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    std::vector<std::string> tok;
    std::string t;
    while (ls >> t) tok.push_back(t);
    if (tok.empty()) continue;
    if (static_cast<long>(rows.size()) >= kMaxBasePoints)
      input_error(path, "more than " + std::to_string(kMaxBasePoints) + " base points; mimic reads at most that many");
    rows.push_back(tok);
  }
  if (rows.empty()) input_error(path, "no base points in the file");
  return rows;
}

double number(const std::string& path, size_t row, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0')
    input_error(path, "base point " + std::to_string(row) + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

void read_reference_base(const std::string& path, const Mesh& F, BasePoints& out) {
  const auto rows = read_rows(path);
  const int L = static_cast<int>(rows.size());
  out.ref_vertex.assign(L, -1);
  out.ref_anchor.resize(L, 3);
  out.names.assign(L, "");
  const Points P = F.positions();
  const PointIndex index(P);
  const double diag = (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
  for (int l = 0; l < L; ++l) {
    const auto& r = rows[l];
    if (r.size() == 6 || r.size() == 1) {
      const double v = number(path, l, r.size() == 6 ? r[2] : r[0]);
      if (v != std::floor(v) || v < 0 || v >= F.n_vertices())
        input_error(path, "base point " + std::to_string(l) + ": vertex id " + (r.size() == 6 ? r[2] : r[0]) +
                              " is not a vertex of the reference (it has " + std::to_string(F.n_vertices()) + ")");
      out.ref_vertex[l] = static_cast<int>(v);
      if (r.size() == 6) out.names[l] = r[1];
      out.ref_anchor.row(l) = P.row(out.ref_vertex[l]);
    } else if (r.size() == 3) {
      const Vec3 x(number(path, l, r[0]), number(path, l, r[1]), number(path, l, r[2]));
      out.ref_anchor.row(l) = x.transpose();
      if (!x.allFinite()) continue;
      double d = 0;
      const int v = index.nearest(x, 1e-6 * diag, &d);
      if (v >= 0) out.ref_vertex[l] = v, out.ref_anchor.row(l) = P.row(v);
    } else {
      input_error(path, "base point " + std::to_string(l) +
                            ": expected 'i name vertex x y z', 'x y z' or a vertex id");
    }
  }
}

void read_target_base(const std::string& path, BasePoints& out, Eigen::MatrixX2d* pixels) {
  const auto rows = read_rows(path);
  const int L = static_cast<int>(rows.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.target.setConstant(L, 3, nan);
  if (pixels) pixels->setConstant(L, 2, nan);
  for (int l = 0; l < L; ++l) {
    const auto& r = rows[l];
    if (r.size() == 7) {
      const bool visible = number(path, l, r[3]) != 0;
      if (visible)
        out.target.row(l) << number(path, l, r[4]), number(path, l, r[5]), number(path, l, r[6]);
      if (out.names.size() == size_t(L) && out.names[l].empty()) out.names[l] = r[1];
    } else if (r.size() == 3) {
      out.target.row(l) << number(path, l, r[0]), number(path, l, r[1]), number(path, l, r[2]);
    } else if (r.size() == 2 && pixels) {
      pixels->row(l) << number(path, l, r[0]), number(path, l, r[1]);
    } else {
      input_error(path, "base point " + std::to_string(l) + ": expected 'i name vertex visible x y z'" +
                            std::string(pixels ? ", 'x y z' or a pixel 'u v'" : " or 'x y z'"));
    }
  }
}

std::string reference_base_text(const std::vector<std::string>& names, const std::vector<int>& vertex,
                                const Points& positions, const std::string& header) {
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  char buf[160];
  for (size_t l = 0; l < vertex.size(); ++l) {
    const std::string name = l < names.size() && !names[l].empty() ? names[l] : "point_" + std::to_string(l);
    if (vertex[l] < 0) {
      out << "nan nan nan  # " << l << " " << name << ": not found\n";
      continue;
    }
    std::snprintf(buf, sizeof buf, " %.6f %.6f %.6f\n", positions(l, 0), positions(l, 1), positions(l, 2));
    out << l << " " << name << " " << vertex[l] << buf;
  }
  return out.str();
}

}  // namespace mimic
