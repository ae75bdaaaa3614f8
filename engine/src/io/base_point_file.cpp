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

// A base point's line: its words, and where it is in the file (1-based, comments counted).
struct Row {
  int line = 0;
  std::vector<std::string> words;
  size_t size() const { return words.size(); }
  const std::string& operator[](size_t i) const { return words[i]; }
};

std::vector<Row> read_rows(const std::string& path) {
  require_file(path);
  std::ifstream in(path);
  std::vector<Row> rows;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    Row row{n, {}};
    std::string t;
    while (ls >> t) row.words.push_back(t);
    if (row.words.empty()) continue;
    if (static_cast<long>(rows.size()) >= kMaxBasePoints)
      input_error(path, "more than " + std::to_string(kMaxBasePoints) + " base points; mimic reads at most that many");
    rows.push_back(std::move(row));
  }
  if (rows.empty()) input_error(path, "no base points in the file");
  return rows;
}

// "line 4: base point 2": where a message about row `l` points.
std::string where(const std::vector<Row>& rows, size_t l) {
  return "line " + std::to_string(rows[l].line) + ": base point " + std::to_string(l);
}

double number(const std::string& path, const std::vector<Row>& rows, size_t l, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') input_error(path, where(rows, l) + ": '" + s + "' is not a number");
  return v;
}

// A word that must be a whole number (a base point's index i, a vertex id): `what` says which.
void whole(const std::string& path, const std::vector<Row>& rows, size_t l, const std::string& s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v) || v != std::floor(v))
    input_error(path, where(rows, l) + ": '" + s + "' is not a whole number, and the line's " + what + " is one");
}

// The end of the message for a line shaped like the other side's file: `what` it looks like.
std::string swapped(const std::string& what) {
  return "; its " + what + ": are --base-ref and --base-target swapped? --base-ref is F's, --base-target T's";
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
      // 'i name vertex x y z': i and the vertex whole numbers, x y z numbers (F's vertex is the anchor).
      if (r.size() == 6) {
        whole(path, rows, l, r[0], "first word, i,");
        whole(path, rows, l, r[2], "third word, the vertex id,");
        for (int c = 3; c < 6; ++c) number(path, rows, l, r[c]);
      }
      const double v = number(path, rows, l, r.size() == 6 ? r[2] : r[0]);
      if (v != std::floor(v) || v < 0 || v >= F.n_vertices())
        input_error(path, where(rows, l) + ": vertex id " + (r.size() == 6 ? r[2] : r[0]) +
                              " is not a vertex of the reference (it has " + std::to_string(F.n_vertices()) + ")");
      out.ref_vertex[l] = static_cast<int>(v);
      if (r.size() == 6) out.names[l] = r[1];
      out.ref_anchor.row(l) = P.row(out.ref_vertex[l]);
    } else if (r.size() == 3) {
      const Vec3 x(number(path, rows, l, r[0]), number(path, rows, l, r[1]), number(path, rows, l, r[2]));
      out.ref_anchor.row(l) = x.transpose();
      if (!x.allFinite()) continue;
      double d = 0;
      const int v = index.nearest(x, 1e-6 * diag, &d);
      if (v >= 0) out.ref_vertex[l] = v, out.ref_anchor.row(l) = P.row(v);
    } else {
      input_error(path, where(rows, l) + ": expected 'i name vertex x y z', 'x y z' or a vertex id" +
                            (r.size() == 7   ? swapped("7 words are a target's base point ('i name vertex visible x y z')")
                             : r.size() == 2 ? swapped("2 words are a target's pixel 'u v'")
                                             : std::string()));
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
      // 'i name vertex visible x y z': every word but the name a number, even where not visible.
      whole(path, rows, l, r[0], "first word, i,");
      whole(path, rows, l, r[2], "third word, the vertex id,");
      const bool visible = number(path, rows, l, r[3]) != 0;
      Vec3 x;
      for (int c = 0; c < 3; ++c) x(c) = number(path, rows, l, r[4 + c]);
      if (visible) out.target.row(l) = x.transpose();
      if (out.names.size() == size_t(L) && out.names[l].empty()) out.names[l] = r[1];
    } else if (r.size() == 3) {
      out.target.row(l) << number(path, rows, l, r[0]), number(path, rows, l, r[1]), number(path, rows, l, r[2]);
    } else if (r.size() == 2 && pixels) {
      pixels->row(l) << number(path, rows, l, r[0]), number(path, rows, l, r[1]);
    } else {
      input_error(path, where(rows, l) + ": expected 'i name vertex visible x y z'" +
                            std::string(pixels ? ", 'x y z' or a pixel 'u v'" : " or 'x y z'") +
                            (r.size() == 6   ? swapped("6 words are a reference's base point ('i name vertex x y z')")
                             : r.size() == 1 ? swapped("one word is a reference's vertex id")
                                             : std::string()));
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
