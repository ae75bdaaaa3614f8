// What a command line got wrong, in the user's words: a misspelt subcommand or option named, with
// the nearest valid one suggested (CLI11 reports what it could not match only after the required
// options, as "--base-ref is required", or as "not expected: 3 --iters").
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "commands.hpp"
#include "mimic/core/error.hpp"
#include "mimic/io/mesh_file.hpp"

namespace mimic::cli {

namespace {

// Edit distance with adjacent swaps (optimal string alignment): "tagret" is one edit from "target".
size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// How far `word` is from `name`: the edit distance, or one more than that to the start of the
// longer of the two, so that "iters" finds "iterations" and "base-reference" finds "base-ref".
size_t nearness(const std::string& word, const std::string& name) {
  size_t best = distance(word, name);
  const size_t n = std::min(word.size(), name.size());
  if (n >= 3) best = std::min(best, distance(word.substr(0, n), name.substr(0, n)) + 1);
  return best;
}

}  // namespace

std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  size_t score = std::max<size_t>(2, word.size() / 3) + 1;  // farther than this suggests nothing
  size_t shared = 0;  // of equally near ones, the one sharing the longest start with `word`
  for (const auto& n : names) {
    const size_t s = nearness(word, n);
    size_t common = 0;
    while (common < std::min(word.size(), n.size()) && word[common] == n[common]) ++common;
    if (s < score || (s == score && !best.empty() && common > shared)) score = s, best = n, shared = common;
  }
  return best;
}

namespace {

// The option names `app` takes, spelt as on the command line: "--target", "-t".
std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::Option* o : app.get_options()) {
    for (const auto& l : o->get_lnames()) out.push_back("--" + l);
    for (const auto& s : o->get_snames()) out.push_back("-" + s);
  }
  return out;
}

bool is_number(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0';
}

}  // namespace

std::string misspelt_word(const CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  const std::vector<std::string> globals = option_names(app);
  const CLI::App* sub = nullptr;
  std::vector<std::string> names;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(s->get_name());
  auto takes_value = [](const CLI::App& a, const std::string& name) {
    const CLI::Option* o = a.get_option_no_throw(name);
    return o && o->get_expected_max() > 0;  // a flag expects none
  };
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a == "--") break;
    const std::string flag = a.substr(0, a.find('='));
    const CLI::App& scope = sub ? *sub : app;
    if (a.size() > 1 && a[0] == '-' && !is_number(a)) {
      std::vector<std::string> valid = option_names(scope);
      if (sub) valid.insert(valid.end(), globals.begin(), globals.end());
      // "-qv" is two short flags; only a long option or a single short one is checked.
      const bool known = std::find(valid.begin(), valid.end(), flag) != valid.end() ||
                         (flag[1] != '-' && flag.size() > 2);
      if (!known) {
        const std::string where = sub ? "'mimic " + sub->get_name() + "'" : std::string("'mimic'");
        const std::string near = nearest(flag, valid);
        return flag + " is not an option of " + where + (near.empty() ? "" : "; did you mean " + near + "?");
      }
      if (a.find('=') == std::string::npos && takes_value(scope, flag)) ++i;  // its value
      continue;
    }
    if (!sub) {
      // The first word that is no option's value names the subcommand.
      if (std::find(names.begin(), names.end(), a) == names.end()) {
        const std::string near = nearest(a, names);
        return "'" + a + "' is not a mimic command" + (near.empty() ? "" : "; did you mean '" + near + "'?") +
               " (the commands: " + [&] {
                 std::string all;
                 for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
                 return all;
               }() + ")";
      }
      for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; }))
        if (c->get_name() == a) sub = c;
    }
  }
  return "";
}

void check_output_path(const std::string& path, const char* option, bool mesh) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (mesh) {
    if (fs::is_directory(path, ec)) input_error(path, std::string(option) + ": is a folder; give the result mesh's file name");
    const std::string ext = extension(path);
    if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".om")
      input_error(path, std::string(option) + ": unsupported output mesh format '" + ext +
                            "' (use .obj, .ply, .off, .stl or .om)");
  } else if (fs::exists(path, ec) && !fs::is_directory(path, ec)) {
    input_error(path, std::string(option) + ": exists and is not a folder");
  }
  // The nearest folder that exists must be one, and writable: the rest is made at the end.
  fs::path dir = mesh ? fs::path(path).parent_path() : fs::path(path);
  if (dir.empty()) dir = ".";
  while (!fs::exists(dir, ec) && dir.has_parent_path() && dir.parent_path() != dir) dir = dir.parent_path();
  if (!fs::exists(dir, ec)) dir = ".";
  if (!fs::is_directory(dir, ec))
    input_error(path, std::string(option) + ": cannot be written: " + dir.string() + " is a file, not a folder");
  if (access(dir.c_str(), W_OK) != 0)
    input_error(path, std::string(option) + ": cannot be written: the folder " + dir.string() + " is not writable");
}

}  // namespace mimic::cli
