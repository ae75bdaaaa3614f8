// MeshIO must come before any mesh type (OpenMesh registers its readers and writers here).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
// clang-format off
#include "mimic/io.hpp"
// clang-format on

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string_view>

#include "mimic/error.hpp"

namespace mimic {

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

namespace {

// OpenMesh chats on stdout/stderr ("[OBJWriter] : write file"); mimic reports problems itself.
void quiet_openmesh() {
  static const bool once = [] {
    omlog().disable();
    omout().disable();
    omerr().disable();
    return true;
  }();
  (void)once;
}

bool file_exists(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

void require_file(const std::string& path) {
  if (path.empty()) throw InputError("no file name given");
  if (!file_exists(path)) input_error(path, "cannot open file (missing or unreadable)");
}

long long file_bytes(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<long long>(n);
}

// Readers that hold a whole file in memory (OBJ, XYZ) refuse one above the limit first: a
// sparse file of a terabyte costs nothing to make.
void require_size(const std::string& path) {
  if (file_bytes(path) > kMaxMeshFileBytes)
    input_error(path, "the file is " + std::to_string(file_bytes(path) >> 20) + " MiB; mimic reads at most " +
                          std::to_string(kMaxMeshFileBytes >> 20) + " MiB");
}

// A count a file's header claims, refused before anything is allocated for it: above the
// limit, or more than the `bytes` left in the file can hold at `each` bytes apiece at least.
void require_count(const std::string& path, const std::string& what, long long count, long long limit,
                   long long each, long long bytes) {
  if (count < 0) input_error(path, "the header claims a negative number of " + what);
  if (count > limit)
    input_error(path, "the header claims " + std::to_string(count) + " " + what + "; mimic reads at most " +
                          std::to_string(limit));
  if (count * each > bytes)
    input_error(path, "the header claims " + std::to_string(count) + " " + what + ", more than the " +
                          std::to_string(bytes) + " bytes after it can hold (truncated?)");
}

// The OBJ files mimic meets (v and f lines, with vt, vn, groups, smoothing and materials to
// skip), in one pass over the file in memory. OpenMesh's reader takes about 60 ms on a face of
// 9.4k vertices: it reads the file twice, line by line through streams. Faces go through
// OpenMesh's importer, as its reader does, so invalid and non-manifold faces fare the same.
// A v or f line that is not numbers is an error naming the line. Any other keyword makes it
// return false, with `m` to be discarded, after checking every v and f line (then OpenMesh's
// reader decides): that reader asserts (aborts) on a face whose vertices did not parse, which
// fuzz_mesh found (tests/regress/mesh/obj_garbage_vertex).
bool read_simple_obj(const std::string& path, TriMesh& m) {
  require_size(path);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) return false;
  OpenMesh::IO::ImporterT<TriMesh> importer(m);
  std::vector<TriMesh::VertexHandle> face;
  bool other = false;
  long line = 0;
  auto bad = [&](const std::string& what) { input_error(path, "line " + std::to_string(line) + ": " + what); };
  const char* p = text.data();
  const char* const end = p + text.size();
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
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
    } else if (!(key.empty() || key[0] == '#' || key == "vt" || key == "vn" || key == "g" || key == "o" || key == "s" ||
                 key == "usemtl" || key == "mtllib")) {
      other = true;
    }
    p = eol + 1;
  }
  return !other;
}

// ---- PLY point clouds ---------------------------------------------------------------------

struct PlyProperty {
  std::string name, type, count_type;  // count_type set for list properties
};
struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> props;
};

int ply_size(const std::string& path, const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  input_error(path, "unknown PLY property type '" + t + "'");
}

double ply_value(const std::string& t, const char* p) {
  auto get = [p](auto v) { std::memcpy(&v, p, sizeof v); return static_cast<double>(v); };
  if (t == "char" || t == "int8") return get(int8_t{});
  if (t == "uchar" || t == "uint8") return get(uint8_t{});
  if (t == "short" || t == "int16") return get(int16_t{});
  if (t == "ushort" || t == "uint16") return get(uint16_t{});
  if (t == "int" || t == "int32") return get(int32_t{});
  if (t == "uint" || t == "uint32") return get(uint32_t{});
  if (t == "float" || t == "float32") return get(float{});
  return get(double{});
}


struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  long lines = 0;  // the header's, the magic's and end_header's among them
  // Whether OpenMesh's binary reader starts the data where the header ends: it does not look
  // for the end of the end_header line but seeks 12 bytes past the end of the word before it
  // (14 after a "\r\n"), which is that line's end only after an element or property line
  // that ends at its last word, with end_header alone on the next and both lines ending alike.
  // After a comment it starts a byte late, after trailing blanks it starts inside the header.
  bool openmesh_binary_start = false;
};

// White space as a stream's >> skips it (the C locale's).
bool blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

// The lines of a text as a reader of words sees them: blank lines skipped, each other split
// into words at white space, numbered on from `number` (the lines before it).
struct WordLines {
  std::istream& in;
  long number;
  std::string line;
  std::vector<std::string_view> words;
  bool next() {  // false at the end
    while (std::getline(in, line)) {
      ++number;
      words.clear();
      for (size_t i = 0; i < line.size();) {
        while (i < line.size() && blank(line[i])) ++i;
        const size_t from = i;
        while (i < line.size() && !blank(line[i])) ++i;
        if (i > from) words.emplace_back(line.data() + from, i - from);
      }
      if (!words.empty()) return true;
    }
    return false;
  }
};

// "1 value", "2 values".
std::string count_of(size_t n, const std::string& what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

// A word of a file in a message: at most 20 characters of it.
std::string quote(std::string_view w) { return "'" + std::string(w.substr(0, 20)) + (w.size() > 20 ? "...'" : "'"); }

// The header, `in` left at the first byte after end_header. Every element's count is checked
// against the limits and against the bytes left (each property takes at least 2 bytes in
// ASCII, a value and a separator), so a header that lies is refused before anything is sized.
// OpenMesh's PLY reader reads the same header as a stream of words, not lines, from the magic
// on: so format is the second line (OpenMesh takes the three words after the magic for it),
// and no line holds a word more than its keyword says, which OpenMesh would take for the next
// keyword (or, after end_header, for the data).
PlyHeader read_ply_header(const std::string& path, std::istream& in) {
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) input_error(path, "not a PLY file (no 'ply' magic)");
  PlyHeader h;
  h.lines = 1;
  bool previous_cr = false, previous_ends_at_word = false;
  std::string previous_word;
  while (std::getline(in, line)) {
    ++h.lines;
    const bool cr = !line.empty() && line.back() == '\r';
    if (cr) line.pop_back();
    std::istringstream ls(line);
    std::string word, extra;
    ls >> word;
    if (h.lines == 2 && word != "format")
      input_error(path, "PLY header line '" + line + "' is not 'format ascii|binary_little_endian|binary_big_endian 1.0', "
                        "which must follow 'ply'");
    if (word == "format") {
      std::string version;
      ls >> h.format >> version;
      if ((h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian") ||
          version != "1.0" || ls >> extra)
        input_error(path, "PLY header line '" + line + "' is not 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (h.lines != 2) input_error(path, "PLY header line '" + line + "' is a second format line");
    } else if (word == "element") {
      PlyElement e;
      // Nothing after the count: OpenMesh's reader splits the header at other whitespace than
      // ours (a vertical tab) and looped forever on what followed it there (fuzz_mesh:
      // tests/regress/mesh/ply_element_line_trailing).
      if (!(ls >> e.name >> e.count) || ls >> extra)
        input_error(path, "PLY header line '" + line + "' is not 'element <name> <count>'");
      h.elements.push_back(e);
    } else if (word == "property") {
      if (h.elements.empty()) input_error(path, "PLY property before any element");
      PlyProperty p;
      ls >> p.type;
      if (p.type == "list") ls >> p.count_type >> p.type;
      ls >> p.name;
      // OpenMesh's PLY reader loops forever on a property line it cannot parse (fuzz_mesh found
      // one without a name: tests/regress/mesh/ply_property_without_name), so each is checked
      // here, before it gets the file: a known type (and count type) and a name.
      if (p.name.empty() || ls >> extra)
        input_error(path, "PLY header line '" + line +
                              "' is not 'property <type> <name>' or 'property list <count type> <type> <name>'");
      ply_size(path, p.type);
      if (!p.count_type.empty()) ply_size(path, p.count_type);
      // OpenMesh takes a scalar's type from either word ("property uchar float" is a float to
      // it, a byte to mimic), so a name must not be a type.
      static const std::vector<std::string> kTypes = {"char", "uchar", "int8", "uint8", "short", "ushort",
                                                      "int16", "uint16", "int", "uint", "int32", "uint32",
                                                      "float", "float32", "double", "float64"};
      if (std::find(kTypes.begin(), kTypes.end(), p.name) != kTypes.end())
        input_error(path, "PLY header line '" + line + "' names a property '" + p.name + "', which is a type");
      h.elements.back().props.push_back(p);
    } else if (word == "end_header") {
      if (ls >> extra) input_error(path, "PLY header line '" + line + "' is not 'end_header' alone");
      h.openmesh_binary_start = line == "end_header" && cr == previous_cr && previous_ends_at_word &&
                                (previous_word == "element" || previous_word == "property");
      break;
    } else if (word == "obj_info") {
      // OpenMesh reads each word after obj_info as a keyword of its own.
      for (std::string w; ls >> w;)
        if (w == "element" || w == "property" || w == "end_header")
          input_error(path, "PLY header line '" + line + "' holds the keyword '" + w + "' after obj_info");
    } else if (!word.empty() && word != "comment") {
      // OpenMesh's PLY reader loops forever on some lines it does not know (fuzz_mesh:
      // tests/regress/mesh/ply_unknown_header_line), so every line is one of the PLY's own.
      input_error(path, "PLY header line '" + line + "' is none of format, element, property, comment, obj_info, end_header");
    }
    previous_word = word, previous_cr = cr, previous_ends_at_word = !line.empty() && !blank(line.back());
  }
  if (h.format.empty()) input_error(path, "PLY header has no format line");
  if (!in) input_error(path, "PLY header has no end_header");
  long long left = file_bytes(path) - static_cast<long long>(in.tellg()) + 1;  // + 1: no final newline
  for (const auto& e : h.elements) {
    long long each = 0;
    for (const auto& p : e.props)
      each += h.format == "ascii" ? 2 : ply_size(path, p.count_type.empty() ? p.type : p.count_type);
    require_count(path, "'" + e.name + "' elements", e.count, e.name == "face" ? kMaxFaces : kMaxVertices, each, left);
    left -= each * e.count;
  }
  return h;
}

bool ply_real_type(const std::string& t) { return t == "float" || t == "float32" || t == "double" || t == "float64"; }

// Whether `w` is, whole, a value of PLY type `t` written in ASCII, and one OpenMesh's reader
// reads whole: an integer in the type's range (a uint's at most an int's: OpenMesh reads
// colours into an int), or a decimal number within float's range (it reads coordinates into
// floats). Of "0.0x", "1e999" or "nan" it reads a part, or nothing, and then either the rest
// as the next value or nothing more at all, and a face's count it then reads is what was on
// its stack before. `n` is the integer's value.
bool ply_ascii_value(const std::string& t, std::string_view w, long long* n = nullptr) {
  size_t i = 0;
  const size_t size = w.size();
  auto digits = [&] {
    const size_t from = i;
    while (i < size && w[i] >= '0' && w[i] <= '9') ++i;
    return i - from;
  };
  if (i < size && (w[i] == '-' || w[i] == '+')) ++i;
  if (ply_real_type(t)) {
    size_t d = digits();
    if (i < size && w[i] == '.') ++i, d += digits();
    if (d == 0) return false;
    if (i < size && (w[i] == 'e' || w[i] == 'E')) {
      ++i;
      if (i < size && (w[i] == '-' || w[i] == '+')) ++i;
      if (digits() == 0) return false;
    }
    return i == size && std::fabs(std::strtod(std::string(w).c_str(), nullptr)) <= std::numeric_limits<float>::max();
  }
  const size_t first = i;
  if (digits() == 0 || i != size || size - first > 10) return false;
  long long v = 0;
  std::from_chars(w.data() + first, w.data() + size, v);
  if (w[0] == '-') v = -v;
  if (n) *n = v;
  const int bytes = t == "char" || t == "uchar" || t == "int8" || t == "uint8" ? 1
                    : t == "short" || t == "ushort" || t == "int16" || t == "uint16" ? 2 : 4;
  const bool is_unsigned = t[0] == 'u';
  const long long top = bytes == 4 ? std::numeric_limits<int32_t>::max() : (1LL << (8 * bytes - !is_unsigned)) - 1;
  const long long bottom = is_unsigned ? 0 : -top - 1;
  return v >= bottom && v <= top;
}

// Every line after an ASCII header, as the readers read them: one element a line (blank lines
// aside), holding exactly the values its properties say, each a value of its type; a list its
// count, a whole number, then that many; and as many lines as the header's counts. OpenMesh's
// reader reads the values as one stream of words, not lines, as often as the header says: a
// line with a value too many or too few shifts every value after it onto another property,
// and it takes a list's count as it stands and loops that many times. It hung on a count of
// 10^22 (fuzz_cloud: tests/regress/cloud/ply_face_count_huge), and a vertex line of six
// values made it read a face's count from a coordinate, -1.000000, as 4294967295, and grow a
// list of that many vertices (fuzz_cloud: tests/regress/cloud/ply_vertex_line_long).
void check_ply_ascii(const std::string& path, std::istream& in, const PlyHeader& h) {
  WordLines lines{in, h.lines, {}, {}};
  const std::vector<std::string_view>& words = lines.words;
  long long total = 0;
  std::string claims;
  for (const auto& e : h.elements) {
    total += e.count;
    claims += (claims.empty() ? "" : ", ") + std::to_string(e.count) + " '" + e.name + "'";
    std::string layout;  // what a line holds, for the messages
    for (const auto& p : e.props)
      layout += (layout.empty() ? "" : " ") + (p.count_type.empty() ? p.name : "<count> <" + p.name + "...>");
    for (long i = 0; i < e.count; ++i) {
      if (!lines.next())
        input_error(path, "the header claims " + std::to_string(e.count) + " '" + e.name + "' elements and the file ends after " +
                              std::to_string(i) + " (truncated?)");
      const std::string where = "line " + std::to_string(lines.number) + ": '" + e.name + "' " + std::to_string(i);
      size_t at = 0;
      auto value = [&](const PlyProperty& p) {
        if (!ply_ascii_value(p.type, words[at]))
          input_error(path, where + ": " + quote(words[at]) + " is not a value of its " + p.type + " '" + p.name +
                                "' (one element a line: '" + layout + "')");
        ++at;
      };
      for (const auto& p : e.props) {
        if (at == words.size())
          input_error(path, where + " has " + count_of(words.size(), "value") + " and ends before its '" + p.name +
                                "' (one element a line: '" + layout + "')");
        if (p.count_type.empty()) {
          value(p);
          continue;
        }
        const std::string_view count = words[at++];
        const size_t left = words.size() - at;
        if (count.find_first_not_of("0123456789") != std::string_view::npos)
          input_error(path, where + ": the count of its list '" + p.name + "' is " + quote(count) +
                                ", not a whole number (one element a line: '" + layout + "')");
        if (count.size() > 9 || static_cast<long long>(left) < std::stoll(std::string(count)))
          input_error(path, where + " says its list has " + std::string(count.substr(0, 20)) + " entries and its line has " +
                                std::to_string(left) + " words after the count");
        long long n = 0;
        if (!ply_ascii_value(p.count_type, count, &n))
          input_error(path, where + " says its list has " + std::string(count) + " entries, more than a " + p.count_type +
                                " count holds");
        for (long long k = 0; k < n; ++k) value(p);
      }
      if (at != words.size())
        input_error(path, where + " has " + count_of(words.size(), "value") + " where its properties take " +
                              std::to_string(at) + " (one element a line: '" + layout + "')");
    }
  }
  if (lines.next())
    input_error(path, "line " + std::to_string(lines.number) + ": the file goes on after the " + std::to_string(total) +
                          " elements its header claims (" + claims + "), one a line");
}

// Walks every element after a binary header, as OpenMesh's reader will: a list's count must
// fit in the bytes left, where the reader would take it as it stands and allocate that many
// entries (2e9 took 8 GB), and the file must hold every element, where the reader would take
// a count it could not read from what was on its stack.
void check_ply_binary(const std::string& path, std::istream& in, const PlyHeader& h) {
  const bool swap = h.format == "binary_big_endian";
  std::vector<char> value(8);
  long long left = file_bytes(path) - static_cast<long long>(in.tellg());
  auto ends = [&](const PlyElement& e, long i) {
    input_error(path, "the file ends inside '" + e.name + "' " + std::to_string(i) + " of the " + std::to_string(e.count) +
                          " its header claims (truncated?)");
  };
  auto read = [&](const PlyElement& e, long i, const std::string& type) {
    const int n = ply_size(path, type);
    if (left < n || !in.read(value.data(), n)) ends(e, i);
    left -= n;
    if (swap) std::reverse(value.begin(), value.begin() + n);
    return ply_value(type, value.data());
  };
  for (const auto& e : h.elements) {
    if (std::all_of(e.props.begin(), e.props.end(), [](const PlyProperty& p) { return p.count_type.empty(); })) {
      long long row = 0;
      for (const auto& p : e.props) row += ply_size(path, p.type);
      if (row * e.count > left) ends(e, row ? static_cast<long>(left / row) : 0);
      in.seekg(row * e.count, std::ios::cur);
      left -= row * e.count;
      continue;
    }
    for (long i = 0; i < e.count; ++i)
      for (const auto& p : e.props) {
        if (p.count_type.empty()) {
          read(e, i, p.type);
          continue;
        }
        const double count = read(e, i, p.count_type);  // a float count type is legal PLY
        const int each = ply_size(path, p.type);
        if (!(count >= 0) || count != std::floor(count) || count * each > static_cast<double>(left)) {
          std::ostringstream says;  // a whole count as one; one past long long's range must not be cast
          if (count >= 0 && count < 9e18 && count == std::floor(count)) says << static_cast<long long>(count);
          else says << count;
          input_error(path, "'" + e.name + "' " + std::to_string(i) + " says its list has " + says.str() +
                                " entries and " + std::to_string(left) + " bytes are left");
        }
        const auto bytes = static_cast<long long>(count) * each;
        in.seekg(bytes, std::ios::cur);
        left -= bytes;
      }
  }
}

// What OpenMesh's PLY reader, which reads mimic's PLY meshes, reads otherwise than the header
// says, refused: it reads the elements up to the first face and no further, and there it
// reads a list but a face's vertex_indices as one value, with a vertex_indices of floats it
// reads integers, a colour of doubles as an integer, and in a binary file coordinates,
// normals and texture coordinates only as floats and doubles, reading nothing for other
// types. What follows is then read from the wrong place: a face's count from a coordinate,
// say, which it takes as it stands.
void check_ply_for_openmesh(const std::string& path, const PlyHeader& h) {
  const bool binary = h.format != "ascii";
  auto refuse = [&](const std::string& what) { input_error(path, what + " (mimic reads PLY meshes with OpenMesh's reader)"); };
  if (binary && !h.openmesh_binary_start)
    refuse("a binary PLY's header must end with an element or property line and then 'end_header', each alone on its "
           "line, with no blank at their ends and the same line ending: OpenMesh's reader would start the data elsewhere");
  bool face = false, vertex = false;
  for (const auto& e : h.elements) {
    if ((e.name == "face" && face) || (e.name == "vertex" && vertex))
      refuse("the PLY header has two '" + e.name + "' elements; OpenMesh's reader reads one");
    face |= e.name == "face", vertex |= e.name == "vertex";
    if (face && e.name != "face") continue;  // after the faces: not read
    for (const auto& p : e.props) {
      const bool indices = e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
      if (!p.count_type.empty() && !indices)
        refuse("the PLY property 'list " + p.count_type + " " + p.type + " " + p.name + "' of '" + e.name +
               "' is a list, and OpenMesh's reader reads no list but a face's vertex_indices");
      if (indices && ply_real_type(p.type))
        refuse("the PLY property '" + p.name + "' of '" + e.name + "' is a list of " + p.type +
               "; OpenMesh's reader reads a face's vertex indices as integers");
      static const std::vector<std::string> kColours = {"red", "green", "blue", "alpha", "diffuse_red", "diffuse_green",
                                                        "diffuse_blue"};  // the face's: the first four
      const auto colour = std::find(kColours.begin(), kColours.end(), p.name);
      if ((p.type == "double" || p.type == "float64") &&
          ((e.name == "vertex" && colour != kColours.end()) || (e.name == "face" && colour < kColours.begin() + 4)))
        refuse("the PLY property '" + p.type + " " + p.name + "' of '" + e.name +
               "' is a colour of doubles; OpenMesh's reader reads colours as floats or integers");
      static const std::vector<std::string> kReals = {"x", "y", "z", "nx", "ny", "nz", "u", "v", "s", "t"};
      if (binary && e.name == "vertex" && p.count_type.empty() && !ply_real_type(p.type) &&
          std::find(kReals.begin(), kReals.end(), p.name) != kReals.end())
        refuse("the PLY property '" + p.type + " " + p.name + "' of '" + e.name + "' is not float or double; " +
               "OpenMesh's reader reads nothing for it in a binary PLY");
    }
  }
}

// OpenMesh's PLY, OFF and OM readers reserve what the header claims before reading the data.
// Returns the faces the header claims (-1 where it says nothing: STL, OM).
long long check_header_counts(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  const long long bytes = file_bytes(path);
  if (ext == ".ply") {
    const PlyHeader h = read_ply_header(path, in);
    // OpenMesh's reader reads what the header says and the data holds, however wrong, and
    // takes a list's count as it stands: it loops (ASCII) or allocates (binary) that many
    // times. So the header is checked for what it reads otherwise than it says, and every
    // element is walked first, as it will read them.
    check_ply_for_openmesh(path, h);
    if (h.format == "ascii")
      check_ply_ascii(path, in, h);
    else
      check_ply_binary(path, in, h);
    for (const auto& e : h.elements)
      if (e.name == "face") return e.count;
  } else if (ext == ".off") {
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
  } else if (ext == ".om") {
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
  if (ext == ".obj" && !read_simple_obj(path, m)) m = TriMesh();
  if (m.n_vertices() == 0) {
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

// Returns false if the PLY holds faces (so it should be read as a mesh).
bool read_ply_cloud(const std::string& path, Target& T) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  const PlyHeader header = read_ply_header(path, in);
  const std::string& format = header.format;
  const std::vector<PlyElement>& elements = header.elements;
  if (format != "ascii" && format != "binary_little_endian")
    input_error(path, "PLY format '" + format + "' is not supported (ascii or binary_little_endian)");
  for (const auto& e : elements)
    if (e.name == "face" && e.count > 0) return false;
  const bool ascii = format == "ascii";
  if (ascii) {  // line by line, as for a mesh: this reader reads words too, and would shift every point after a line too long
    const auto start = in.tellg();
    check_ply_ascii(path, in, header);
    in.clear();
    in.seekg(start);
  }
  for (const auto& e : elements) {
    if (e.name != "vertex") {
      // Elements before the vertices must be skipped; only fixed-size ones can be.
      for (const auto& p : e.props)
        if (!p.count_type.empty()) input_error(path, "PLY list element before 'vertex' is not supported");
      if (ascii)
        for (long i = 0; i < e.count && in; ++i) std::getline(in, line);
      else {
        long bytes = 0;
        for (const auto& p : e.props) bytes += ply_size(path, p.type);
        in.ignore(bytes * e.count);
      }
      continue;
    }
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      const auto& n = e.props[k].name;
      if (!e.props[k].count_type.empty()) input_error(path, "PLY vertex list properties are not supported");
      if (n == "x") ix = int(k);
      if (n == "y") iy = int(k);
      if (n == "z") iz = int(k);
      if (n == "nx") inx = int(k);
      if (n == "ny") iny = int(k);
      if (n == "nz") inz = int(k);
    }
    if (ix < 0 || iy < 0 || iz < 0) input_error(path, "PLY vertices lack x, y or z");
    const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
    T.points.resize(e.count, 3);
    if (normals) T.normals.resize(e.count, 3);
    std::vector<double> vals(e.props.size());
    std::vector<int> offset(e.props.size());
    int stride = 0;
    for (size_t k = 0; k < e.props.size(); ++k) offset[k] = stride, stride += ply_size(path, e.props[k].type);
    std::vector<char> buf(stride);
    for (long i = 0; i < e.count; ++i) {
      if (ascii) {
        for (auto& v : vals) in >> v;
      } else {
        in.read(buf.data(), stride);
        for (size_t k = 0; k < vals.size(); ++k) vals[k] = ply_value(e.props[k].type, buf.data() + offset[k]);
      }
      if (!in) input_error(path, "PLY ends after " + std::to_string(i) + " of " + std::to_string(e.count) + " vertices");
      T.points.row(i) << vals[ix], vals[iy], vals[iz];
      if (normals) T.normals.row(i) = Vec3(vals[inx], vals[iny], vals[inz]).normalized().transpose();
    }
    return true;
  }
  input_error(path, "PLY has no vertex element");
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

// ---- all-or-nothing output ---------------------------------------------------------------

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
