// mimic: transfer an expression seen in a depth image onto a reference face mesh.
// Exit codes: 0 success, 2 bad usage or input, 1 internal failure, 130 cancelled (Ctrl-C).
#include <omp.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "builtin.hpp"
#include "commands.hpp"
#include "mimic/plugin.hpp"

namespace {

// Plugins named by MIMIC_PLUGIN_PATH, then by each --plugin, in order (docs/plugins.md).
void load_plugins(mimic::cli::Globals& g, const std::vector<std::string>& given) {
  std::vector<std::string> libs;
  if (const char* env = std::getenv("MIMIC_PLUGIN_PATH")) libs = mimic::plugin_path_libraries(env);
  libs.insert(libs.end(), given.begin(), given.end());
  for (const auto& lib : libs) {
    const mimic::LoadedPlugin p = mimic::load_plugin(lib, g.registry);
    if (p.strategies.empty() && !g.quiet) std::cerr << "mimic: warning: " << lib << ": plugin registers no strategy\n";
    if (g.verbose) {
      std::cerr << "mimic: plugin " << p.name << " " << p.version << " (" << lib << "):";
      for (size_t i = 0; i < p.strategies.size(); ++i) std::cerr << (i ? ", " : " ") << p.strategies[i];
      std::cerr << "\n";
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Spin-waiting OpenMP threads slow the serial code between parallel regions on 2 shared cores.
  setenv("OMP_WAIT_POLICY", "passive", 0);
  using namespace mimic;
  cli::Globals g;
  CLI::App app{"mimic: put the expression seen in a depth image of person B onto person A's face mesh"};
  app.require_subcommand(1);
  app.add_option("--threads", g.threads, "worker threads (0: all cores)")->check(cli::kNonNegative);
  app.add_flag("-q,--quiet", g.quiet, "no progress on stderr");
  app.add_flag("-v,--verbose", g.verbose, "more detail on stderr");
  std::vector<std::string> plugins;
  app.add_option("--plugin", plugins,
                 "load strategies from a plugin library (repeatable); MIMIC_PLUGIN_PATH lists more, "
                 "':'-separated files or directories")
      ->type_name("LIB")
      ->allow_extra_args(false);
  std::vector<cli::Command> commands;
  try {
    register_builtin_plugins(g.registry);
    for (auto add : {cli::add_transfer, cli::add_sequence, cli::add_eval, cli::add_bench, cli::add_list, cli::add_picture}) commands.push_back(add(app, g));
  } catch (const std::exception& e) {
    std::cerr << "mimic: internal error: " << e.what() << "\n";
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "mimic: " << e.what() << "\n";
    std::cerr << "run 'mimic --help' or 'mimic <command> --help' for usage\n";
    return 2;
  }
  if (g.threads > 0) omp_set_num_threads(g.threads);
  // The one place errors become exit codes: bad input 2, anything else 1.
  auto guarded = [](auto&& run) -> int {
    try {
      return run();
    } catch (const InputError& e) {
      std::cerr << "mimic: error: " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "mimic: internal error: " << e.what() << "\n";
      return 1;
    }
  };
  if (const int code = guarded([&] { return load_plugins(g, plugins), 0; })) return code;
  for (const auto& c : commands)
    if (c.app->parsed()) return guarded(c.run);
  return 2;
}
