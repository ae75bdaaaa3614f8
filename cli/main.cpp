// mimic: transfer an expression seen in a depth image onto a reference face mesh.
// Exit codes: 0 success, 2 bad usage or input, 1 internal failure, 130 cancelled (Ctrl-C).
#include <dlfcn.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>
#include <omp.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "builtin.hpp"
#include "commands.hpp"
#include "mimic/strategy/plugin.hpp"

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

// OpenBLAS starts its threads when it is loaded, before main. CHOLMOD's BLAS calls on a face
// mesh are small, and those threads spun in sched_yield between them (65k calls, the larger
// part of the system time of one shared c01 fit) for no gain; one BLAS thread also gives the
// same answer at any --threads. Asked through dlsym, so another BLAS works too.
void single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS")) return;  // the user's choice
  if (auto* set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

// An idle OpenMP thread should sleep, not spin: spinning took a core from the serial code
// between parallel regions (0.3 s of CPU per shared c01 fit, on 2 cores shared with other work).
// libgomp reads OMP_WAIT_POLICY once, in its initialiser, before main, so a setenv in main is
// too late; and libc's initialiser resets the environment to the array the kernel passed, after
// the executable's preinit functions (which run before every library's), so a setenv there is
// lost as well. The array itself survives: for the initialisers, an entry none of them reads
// (the shell's "_", OLDPWD, SHLVL) is lent to OMP_WAIT_POLICY=passive, and main gives it back.
// With none of those, or with OMP_WAIT_POLICY set by the user, nothing changes.
char kPassive[] = "OMP_WAIT_POLICY=passive";
char** lent_array = nullptr;
char** lent_slot = nullptr;
char* lent_entry = nullptr;

void lend_environment_slot(int, char**, char** envp) {
  auto starts = [](const char* s, const char* prefix) { return std::strncmp(s, prefix, std::strlen(prefix)) == 0; };
  for (char** e = envp; *e; ++e)
    if (starts(*e, "OMP_WAIT_POLICY=")) return;
  for (const char* name : {"_=", "OLDPWD=", "SHLVL="})
    for (char** e = envp; *e; ++e)
      if (starts(*e, name)) {
        lent_array = envp, lent_slot = e, lent_entry = *e;
        *e = kPassive;
        return;
      }
}
__attribute__((section(".preinit_array"), used)) void (*const preinit)(int, char**, char**) = lend_environment_slot;

void return_environment_slot() {
  if (!lent_slot) return;
  if (environ == lent_array) *lent_slot = lent_entry;  // nobody has copied the array since
  else putenv(lent_entry);
}

}  // namespace

// A fit allocates and frees the same few large buffers (positions, sparse systems, box trees)
// over and over. glibc gives the top of the heap back to the kernel whenever 128 KiB are free
// there, and the next allocation faults every page in again, zeroed: that was a sixth of a
// fit's CPU time, as system time. The heap now keeps what it has grown to (a run's peak, which
// it reaches anyway), and large blocks come from it rather than from fresh mappings.
//
// Even so, the first touch of each 4 KiB page faults, and on this kind of virtual machine a
// fault is dear: 11k of them were 40% of a shared c01 fit's CPU time. So the heap reserves
// 1 GiB of address space up front (untouched, it costs no memory) and asks for transparent
// huge pages there, where the kernel gives them on request ("madvise" mode, Debian's default):
// one fault per 2 MiB. One arena for every thread, so that the threads' blocks come from it
// too. A larger run's heap grows past the reserve in ordinary pages. Under a limit on address
// space or data (ulimit -v, -d) the reserve would count against it, so there is none; and
// MIMIC_NO_THP=1 turns it off, to compare.
void keep_heap() {
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  if (std::getenv("MIMIC_NO_THP")) return;
  for (int limit : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit r{};
    if (getrlimit(limit, &r) != 0 || r.rlim_cur != RLIM_INFINITY) return;
  }
  constexpr uintptr_t kReserve = uintptr_t{1} << 30, kHugePage = uintptr_t{2} << 20;
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_TOP_PAD, static_cast<int>(kReserve));
  const auto before = reinterpret_cast<uintptr_t>(sbrk(0));
  void* volatile grow = malloc(1 << 20);  // more than the heap has free: it grows by this and the pad
  free(grow);
  const auto after = reinterpret_cast<uintptr_t>(sbrk(0));
  const uintptr_t from = (before + kHugePage - 1) & ~(kHugePage - 1);
  if (after > from) madvise(reinterpret_cast<void*>(from), after - from, MADV_HUGEPAGE);
}

int main(int argc, char** argv) {
  return_environment_slot();
  single_threaded_blas();
  keep_heap();
  using namespace mimic;
  cli::Globals g;
  CLI::App app{"mimic: put the expression seen in a depth image of person B onto person A's face mesh"};
  app.require_subcommand(1);
  // MIMIC_VERSION is CMake's project version (CMakeLists.txt, project()).
  app.set_version_flag("--version", std::string("mimic ") + MIMIC_VERSION, "print mimic's version and exit");
  cli::add_global_options(app, g);
  std::vector<std::string> plugins;
  app.add_option("--plugin", plugins,
                 "load strategies from a plugin library (repeatable); MIMIC_PLUGIN_PATH lists more, "
                 "':'-separated files or directories")
      ->type_name("LIB")
      ->allow_extra_args(false);
  std::vector<cli::Command> commands;
  try {
    register_builtin_plugins(g.registry);
    for (auto add : {cli::add_transfer, cli::add_sequence, cli::add_eval, cli::add_bench, cli::add_list, cli::add_picture, cli::add_view, cli::add_landmarks}) {
      commands.push_back(add(app, g));
      // Users put these after the subcommand by habit (`mimic transfer ... --quiet`).
      cli::add_global_options(*commands.back().app, g);
    }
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
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A word it does not know is named first: CLI11 would report what it missed because of it.
    const std::string wrong = cli::misspelt_word(app, argc, argv);
    std::cerr << "mimic: " << (wrong.empty() ? std::string(e.what()) : wrong) << "\n";
    std::cerr << "run 'mimic --help' or 'mimic <command> --help' for usage\n";
    return 2;
  }
  if (g.threads > 0) omp_set_num_threads(g.threads);
  // The one place errors become exit codes: bad input 2, anything else 1. An input too large for
  // the memory there is (or a ulimit) is the input's problem, not mimic's: 2, with no output
  // written, as for any other refused input.
  auto guarded = [](auto&& run) -> int {
    try {
      return run();
    } catch (const InputError& e) {
      std::cerr << "mimic: error: " << e.what() << "\n";
      return 2;
    } catch (const std::bad_alloc&) {
      std::cerr << "mimic: error: out of memory: the inputs need more memory than this process may use\n";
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
