// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This file: the files of a video's frames.
#include "mimic/video/frames.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "mimic/core/error.hpp"
#include "mimic/io/mesh_file.hpp"

namespace mimic {

namespace fs = std::filesystem;

namespace {

// The frames a printf pattern names: the numbers its folder holds, lowest to highest, all of them.
std::vector<std::string> pattern_frames(const std::string& pattern) {
  const fs::path p(pattern);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) input_error(pattern, "its folder " + dir.string() + " does not exist");
  auto name = [&](long k) {
    std::vector<char> buf(pattern.size() + 32);
    std::snprintf(buf.data(), buf.size(), pattern.c_str(), static_cast<int>(k));
    return std::string(buf.data());
  };
  // Which numbers exist: parse each file name in the folder against the pattern's name part.
  const std::string leaf = p.filename().string();
  const auto pct = leaf.find('%');
  const auto conv = leaf.find('d', pct);
  if (pct == std::string::npos || conv == std::string::npos || leaf.find('%', pct + 1) != std::string::npos)
    input_error(pattern, "a frame pattern needs exactly one %d (like frame_%04d.png) in its file name");
  const std::string head = leaf.substr(0, pct), tail = leaf.substr(conv + 1);
  long lo = -1, hi = -1;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.size() <= head.size() + tail.size() || f.compare(0, head.size(), head) != 0 ||
        f.compare(f.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string digits = f.substr(head.size(), f.size() - head.size() - tail.size());
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    const long k = std::stol(digits);
    if (fs::path(name(k)).filename() != f) continue;  // another width of number
    lo = lo < 0 ? k : std::min(lo, k), hi = std::max(hi, k);
  }
  if (lo < 0) input_error(pattern, "no file matches this frame pattern");
  std::vector<std::string> out;
  for (long k = lo; k <= hi; ++k) {
    out.push_back(name(k));
    if (!fs::exists(out.back()))
      input_error(out.back(), "frame " + std::to_string(k) + " is missing (the pattern's frames run " +
                                  std::to_string(lo) + ".." + std::to_string(hi) + ")");
  }
  return out;
}
}  // namespace

std::vector<std::string> list_frames(const std::string& spec, const std::string& ext) {
  std::vector<std::string> out;
  if (spec.find('%') != std::string::npos) {
    out = pattern_frames(spec);
  } else if (fs::is_directory(spec)) {
    for (const auto& e : fs::directory_iterator(spec))
      if (e.is_regular_file() && extension(e.path().string()) == ext) out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    if (out.empty()) input_error(spec, "the folder holds no " + ext + " files");
  } else {
    std::ifstream in(spec);
    if (!in) input_error(spec, "cannot open (not a frame pattern with %d, a folder, or a list file)");
    const fs::path dir = fs::path(spec).parent_path();
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      line = line.substr(0, line.find('#'));
      line.erase(0, line.find_first_not_of(" \t\r"));
      line.erase(line.find_last_not_of(" \t\r") + 1);
      if (line.empty()) continue;
      const fs::path f = fs::path(line).is_absolute() ? fs::path(line) : dir / line;
      if (!fs::exists(f)) input_error(f.string(), "missing (line " + std::to_string(n) + " of " + spec + ")");
      out.push_back(f.string());
    }
    if (out.empty()) input_error(spec, "the list names no frames");
  }
  return out;
}

}  // namespace mimic
