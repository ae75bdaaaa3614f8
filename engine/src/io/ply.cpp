// io: reading and writing files, one file per format.
// This file: PLY, its header checked as OpenMesh's reader will read it, and PLY clouds.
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

namespace {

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

}  // namespace

// Whether `w` is, whole, a value of PLY type `t` written in ASCII, and one OpenMesh's reader
// reads whole: an integer in the type's range (a uint's at most an int's: OpenMesh reads
// colours into an int), or a decimal number within float's range (it reads coordinates into
// floats). Of "0.0x", "1e999" or "nan" it reads a part, or nothing, and then either the rest
// as the next value or nothing more at all, and a face's count it then reads is what was on
// its stack before. `n` is the integer's value.
bool ply_ascii_value(const std::string& t, std::string_view w, long long* n) {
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


namespace {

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

}  // namespace

// OpenMesh's reader reads what the header says and the data holds, however wrong, and takes a
// list's count as it stands: it loops (ASCII) or allocates (binary) that many times. So the
// header is checked for what it reads otherwise than it says, and every element is walked
// first, as it will read them.
long long check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const PlyHeader h = read_ply_header(path, in);
  check_ply_for_openmesh(path, h);
  if (h.format == "ascii")
    check_ply_ascii(path, in, h);
  else
    check_ply_binary(path, in, h);
  for (const auto& e : h.elements)
    if (e.name == "face") return e.count;
  return -1;
}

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

}  // namespace mimic::io_detail
