// io: reading and writing files, one file per format.
// This file: the OFF header and data checked as OpenMesh's reader will read them.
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

long long check_off_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const long long bytes = file_bytes(path);
  // "[ST][C][N][4][n]OFF", then "nV nF nE". OpenMesh's reader takes the next two words as
  // the counts, whatever they are: a comment there made it reserve 2e9 vertices (found by
  // fuzz_mesh), and the counts of binary OFF are not checked here, so both are refused.
  std::string first_line, magic, rest;
  std::getline(in, first_line);
  std::istringstream first(first_line);
  first >> magic;
  // OpenMesh's reader takes a first word that merely starts like OFF ("OFFouter)0R", found by
  // fuzz_mesh: tests/regress/mesh/off_magic_glued) and reads counts from it that make it
  // allocate gigabytes, so the word must be one of the OFF magics and nothing else.
  static const std::regex kMagic("(ST)?C?N?4?n?OFF");
  if (!std::regex_match(magic, kMagic))
    input_error(path, "not an OFF file: its first word is '" + magic + "', not OFF (or COFF, NOFF, STOFF, 4OFF, nOFF ...)");
  // OpenMesh skips the rest of the magic's line and reads the counts from the next; counts on
  // the magic's line left it reading them from the data, or from nothing at the end of the
  // file, and reserving what an uninitialised count said (fuzz_mesh:
  // tests/regress/mesh/off_counts_on_magic_line).
  if (first >> rest) {
    if (rest == "BINARY") input_error(path, "binary OFF is not supported (use ASCII OFF, OBJ or PLY)");
    input_error(path, "the OFF header's first line must be '" + magic + "' alone; put the vertex and face counts on the next line");
  }
  // OpenMesh's reader reads the rest as a stream of words, not lines: the three counts; then
  // for each vertex three coordinates (and three normals in NOFF), which may run onto the
  // next line, and the rest of their line apart (colours, texture coordinates); then for each
  // face its count and that many indices, and only in COFF the rest of their line apart. A
  // word too many or too few, or one it reads only a part of, shifts what follows onto other
  // values: it took a face's count from the middle of another face (fuzz_mesh:
  // tests/regress/mesh/off_vertex_line_short) and looped 4294967295 times. And where it
  // cannot read a count at all it loops as often as the one before said. So every line is
  // checked as it will read it: a line for each, as many as the counts say.
  WordLines lines{in, 1, {}, {}};
  const std::vector<std::string_view>& words = lines.words;
  auto whole = [](std::string_view w, long long& n) {  // a whole number unsigned int holds, as OpenMesh reads them
    if (w.empty() || w.size() > 10 || w.find_first_not_of("0123456789") != std::string_view::npos) return false;
    std::from_chars(w.data(), w.data() + w.size(), n);
    return n <= std::numeric_limits<uint32_t>::max();
  };
  long long nv = 0, nf = 0, ne = 0;
  if (!lines.next() || !(std::istringstream(std::string(words[0])) >> nv) || words.size() < 2 ||
      !(std::istringstream(std::string(words[1])) >> nf))
    input_error(path, "the OFF header has no vertex and face counts after '" + magic +
                          "' (a comment there is not supported)");
  // A vertex takes at least "0 0 0\n", a face "3 0 1 2\n".
  require_count(path, "vertices", nv, kMaxVertices, 6, bytes);
  require_count(path, "faces", nf, kMaxFaces, 8, bytes - 6 * nv);
  if (words.size() != 3 || !whole(words[0], nv) || !whole(words[1], nf) || !whole(words[2], ne))
    input_error(path, "line " + std::to_string(lines.number) + ": the OFF counts line is '" + lines.line.substr(0, 40) +
                          "', not '<vertices> <faces> <edges>', three whole numbers alone");
  const bool normals = magic.find('N') != std::string::npos, coff = magic.find('C') != std::string::npos;
  const size_t coordinates = normals ? 6 : 3;
  for (long long v = 0; v < nv; ++v) {
    if (!lines.next())
      input_error(path, "the header claims " + std::to_string(nv) + " vertices and the file ends after " +
                            std::to_string(v) + " (truncated?)");
    const std::string where = "line " + std::to_string(lines.number) + ": vertex " + std::to_string(v);
    if (words.size() < coordinates)
      input_error(path, where + " has " + count_of(words.size(), "number") + " where it needs " +
                            std::to_string(coordinates) + (normals ? " (x y z nx ny nz)" : " (x y z)") + ", one vertex a line");
    for (size_t k = 0; k < coordinates; ++k)
      if (!ply_ascii_value("float", words[k]))
        input_error(path, where + ": " + quote(words[k]) + " is not a number (a finite float)");
  }
  for (long long f = 0; f < nf; ++f) {
    if (!lines.next())
      input_error(path, "the header claims " + std::to_string(nf) + " faces and the file ends after " +
                            std::to_string(f) + " (truncated?)");
    const std::string where = "line " + std::to_string(lines.number) + ": face " + std::to_string(f);
    const std::string_view count = words[0];
    const size_t left = words.size() - 1;
    long long n = 0;
    if (count.find_first_not_of("0123456789") != std::string_view::npos || count.size() > 9 ||
        (n = std::stoll(std::string(count))) > static_cast<long long>(left))
      input_error(path, where + " says it has " + std::string(count.substr(0, 20)) + " corners and its line has " +
                            std::to_string(left) + " words after the count");
    for (long long k = 1; k <= n; ++k) {
      long long index = 0;
      if (!whole(words[k], index)) input_error(path, where + ": " + quote(words[k]) + " is not a vertex index");
    }
    // What follows the indices, a colour, OpenMesh reads apart in COFF, and as the next face otherwise.
    if (!coff && static_cast<long long>(left) != n)
      input_error(path, where + " has " + count_of(left - n, "word") + " after its " + count_of(n, "corner") +
                            " (a face's colour needs COFF)");
  }
  return nf;
}

}  // namespace mimic::io_detail
