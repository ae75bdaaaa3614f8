// video: a performance, frame by frame: the sequence tracker, its filters and its frames.
// This file: the files of a video's frames.
#include "mimic/video/frames.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <system_error>

#include "mimic/core/error.hpp"
#include "mimic/io/mesh_file.hpp"

namespace mimic {

namespace fs = std::filesystem;

std::optional<FramePattern> parse_frame_pattern(const std::string& text) {
  const auto slash = text.rfind('/');
  const std::string folder = slash == std::string::npos ? "" : text.substr(0, slash + 1);
  const std::string leaf = text.substr(folder.size());
  const auto pct = leaf.find('%');
  if (pct == std::string::npos) return std::nullopt;
  auto refuse = [&](const std::string& why) {
    input_error(text, "the file name '" + leaf + "' " + why +
                          ": a frame pattern's file name holds exactly one %d or %0Nd (like frame_%04d.png) and no "
                          "other '%' (a folder's name is taken as written)");
  };
  if (leaf.find('%', pct + 1) != std::string::npos) refuse("holds more than one '%'");
  size_t at = pct + 1;
  int width = 0;
  if (at < leaf.size() && leaf[at] == '0') {
    ++at;
    if (at >= leaf.size() || leaf[at] < '1' || leaf[at] > '9') refuse("has a '%0' without a width from 1 to 9 after it");
    width = leaf[at++] - '0';
  }
  if (at >= leaf.size() || leaf[at] != 'd') refuse("has a '%' that is not %d or %0Nd");
  FramePattern p;
  p.folder = folder.empty() ? "" : folder.substr(0, folder.size() - 1);
  if (folder == "/") p.folder = "/";
  p.head = leaf.substr(0, pct), p.tail = leaf.substr(at + 1), p.width = width;
  return p;
}

namespace {
std::string padded(long k, int width) {
  std::string digits = std::to_string(k);
  if (static_cast<int>(digits.size()) < width) digits.insert(0, width - digits.size(), '0');
  return digits;
}
}  // namespace

std::string FramePattern::name(long k) const {
  const std::string file = head + padded(k, width) + tail;
  if (folder.empty()) return file;
  return folder.back() == '/' ? folder + file : folder + "/" + file;
}

bool FramePattern::match(const std::string& f, long& k) const {
  if (f.size() <= head.size() + tail.size() || f.compare(0, head.size(), head) != 0 ||
      f.compare(f.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  const std::string digits = f.substr(head.size(), f.size() - head.size() - tail.size());
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  k = std::stol(digits);
  return digits == padded(k, width);  // not another width of number
}

namespace {

// The frames a pattern names: the numbers its folder holds, lowest to highest, all of them.
std::vector<std::string> pattern_frames(const std::string& text, const FramePattern& p) {
  const fs::path dir = p.folder.empty() ? fs::path(".") : fs::path(p.folder);
  if (!fs::is_directory(dir)) input_error(text, "its folder " + dir.string() + " does not exist");
  long lo = -1, hi = -1;
  for (const auto& e : fs::directory_iterator(dir)) {
    long k = 0;
    if (!p.match(e.path().filename().string(), k)) continue;
    lo = lo < 0 ? k : std::min(lo, k), hi = std::max(hi, k);
  }
  if (lo < 0) input_error(text, "no file matches this frame pattern");
  std::vector<std::string> out;
  for (long k = lo; k <= hi; ++k) {
    out.push_back(p.name(k));
    if (!fs::exists(out.back()))
      input_error(out.back(), "frame " + std::to_string(k) + " is missing (the pattern's frames run " +
                                  std::to_string(lo) + ".." + std::to_string(hi) + ")");
  }
  return out;
}

}  // namespace

std::vector<std::string> list_frames(const std::string& spec, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  const std::optional<FramePattern> pattern = fs::exists(spec, ec) ? std::nullopt : parse_frame_pattern(spec);
  if (pattern) {
    out = pattern_frames(spec, *pattern);
  } else if (fs::is_directory(spec)) {
    for (const auto& e : fs::directory_iterator(spec))
      if (e.is_regular_file() && extension(e.path().string()) == ext) out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    if (out.empty()) input_error(spec, "the folder holds no " + ext + " files");
  } else {
    std::ifstream in(spec);
    if (!in) input_error(spec, "cannot open (not a frame pattern with %0Nd, a folder, or a list file)");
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
