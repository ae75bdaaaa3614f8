// io: reading and writing files, one file per format.
// This file: what every reader shares.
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

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

namespace io_detail {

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

void require_size(const std::string& path) {
  if (file_bytes(path) > kMaxMeshFileBytes)
    input_error(path, "the file is " + std::to_string(file_bytes(path) >> 20) + " MiB; mimic reads at most " +
                          std::to_string(kMaxMeshFileBytes >> 20) + " MiB");
}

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

std::string count_of(size_t n, const std::string& what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

std::string quote(std::string_view w) { return "'" + std::string(w.substr(0, 20)) + (w.size() > 20 ? "...'" : "'"); }

}  // namespace io_detail
}  // namespace mimic
