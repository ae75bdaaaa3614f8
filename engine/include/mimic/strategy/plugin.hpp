#pragma once
// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// Plugins from outside: a shared library that adds strategies to mimic's registries at run time.
//
// A plugin exports one C entry point, `mimic_plugin_info`, returning a pointer to a static
// PluginInfo. The loader reads `abi_version` first and calls `register_strategies` only if it
// equals this mimic's MIMIC_PLUGIN_ABI_VERSION. Write a plugin with the MIMIC_PLUGIN macro:
//
//   #include "mimic/strategy/plugin.hpp"
//   static void add(mimic::Registry& r) { r.correspondence.add(my_info()); }
//   MIMIC_PLUGIN("my-plugin", "1.0", add)
//
// and load it with `mimic --plugin path/to/libmy.so ...` or MIMIC_PLUGIN_PATH. docs/plugins.md
// is the walk-through.
//
// The ABI rule. A plugin shares C++ types with mimic: Registry (its families), StrategyInfo,
// ParamSpec, Params, the strategy interfaces and what they see (Mesh, Target, BasePoints,
// PointIndex, IterationContext, Pair, Constraint, the detector's GreyImage and Detection). Any change to the layout or the virtual functions of
// those, or to PluginInfo after its first member, bumps MIMIC_PLUGIN_ABI_VERSION; a plugin built
// against another version is refused with a message, never called. `abi_version` stays the
// first member of PluginInfo forever, so that any mimic can read it from any plugin.
#include <string>
#include <vector>

#include "mimic/strategy/registry.hpp"

// The plugin ABI this mimic speaks. See the rule above.
#define MIMIC_PLUGIN_ABI_VERSION 2

// The symbol the loader looks up with dlsym.
#define MIMIC_PLUGIN_ENTRY_POINT "mimic_plugin_info"

#if defined(_WIN32)
#define MIMIC_PLUGIN_EXPORT __declspec(dllexport)
#else
#define MIMIC_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

namespace mimic {

struct PluginInfo {
  int abi_version;   // MIMIC_PLUGIN_ABI_VERSION the plugin was built with; always first
  const char* name;  // short name, for messages and --verbose
  const char* version;
  // Adds the plugin's strategies with registry.<family>.add(...). The registry already holds
  // the built-in strategies and those of plugins loaded earlier. Throwing (e.g. InputError, or
  // the one add() throws for a name already taken) refuses the whole plugin.
  void (*register_strategies)(Registry& registry);
};

// What the loader did with one library.
struct LoadedPlugin {
  std::string path;     // as given
  std::string name, version;
  std::vector<std::string> strategies;  // "family name", in registration order
};

// Loads the plugin library at `path` and adds its strategies to `registry`, all or nothing.
// Throws InputError("<path>: ...") if the file is missing or cannot be loaded, has no
// mimic_plugin_info entry point, was built for another plugin ABI, or registers a strategy whose
// name is already taken. The library stays loaded for the life of the process.
LoadedPlugin load_plugin(const std::string& path, Registry& registry);

// The plugin libraries named by a MIMIC_PLUGIN_PATH-style list: entries separated by ':', each
// a library file or a directory whose *.so files are all taken (sorted by name). Empty entries
// are skipped; a missing entry throws InputError("MIMIC_PLUGIN_PATH: ...").
std::vector<std::string> plugin_path_libraries(const std::string& list);

}  // namespace mimic

// The entry point every plugin defines (MIMIC_PLUGIN does it for you).
extern "C" MIMIC_PLUGIN_EXPORT const mimic::PluginInfo* mimic_plugin_info();

// Defines the entry point: MIMIC_PLUGIN("name", "version", function taking mimic::Registry&).
#define MIMIC_PLUGIN(NAME, VERSION, REGISTER)                                                  \
  extern "C" MIMIC_PLUGIN_EXPORT const ::mimic::PluginInfo* mimic_plugin_info() {              \
    static const ::mimic::PluginInfo info{MIMIC_PLUGIN_ABI_VERSION, NAME, VERSION, REGISTER}; \
    return &info;                                                                              \
  }
