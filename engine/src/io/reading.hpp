#pragma once
// io: reading and writing files, one file per format.
// (engine-private).
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/geometry/mesh.hpp"
#include "mimic/geometry/target.hpp"

namespace mimic::io_detail {

// OpenMesh chats on stdout/stderr ("[OBJWriter] : write file"); mimic reports problems itself.
void quiet_openmesh();
bool file_exists(const std::string& path);
// InputError naming `path` unless it can be opened.
void require_file(const std::string& path);
long long file_bytes(const std::string& path);  // 0 where unknown
// Readers that hold a whole file in memory (OBJ, XYZ) refuse one above kMaxMeshFileBytes first:
// a sparse file of a terabyte costs nothing to make.
void require_size(const std::string& path);
// A count a file's header claims, refused before anything is allocated for it: above the
// limit, or more than the `bytes` left in the file can hold at `each` bytes apiece at least.
void require_count(const std::string& path, const std::string& what, long long count, long long limit,
                   long long each, long long bytes);

// White space as a stream's >> skips it (the C locale's).
inline bool blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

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
std::string count_of(size_t n, const std::string& what);
// A word of a file in a message: at most 20 characters of it.
std::string quote(std::string_view w);

// Formats, each in its own file. The header checks return the faces a header claims (-1
// where it says nothing); OpenMesh's readers reserve what it claims before reading the data.
void read_obj(const std::string& path, TriMesh& m);         // obj.cpp
long long check_ply_header(const std::string& path);        // ply.cpp
long long check_off_header(const std::string& path);        // off.cpp
// ply.cpp: a PLY point cloud; false if the PLY holds faces (so it should be read as a mesh).
bool read_ply_cloud(const std::string& path, Target& T);
// Whether `w` is, whole, a PLY ASCII value of type `t` as OpenMesh's reader reads it (ply.cpp).
bool ply_ascii_value(const std::string& t, std::string_view w, long long* n = nullptr);

}  // namespace mimic::io_detail
