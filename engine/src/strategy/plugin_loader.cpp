// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// Loading plugin libraries (dlopen) and MIMIC_PLUGIN_PATH. See mimic/plugin.hpp.
#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "mimic/strategy/plugin.hpp"

namespace mimic {

namespace {

namespace fs = std::filesystem;

// The names `after` has beyond the first `before` entries: what a plugin added to a family.
template <class T>
void added(const Family<T>& after, size_t before, std::vector<std::string>& names) {
  for (size_t i = before; i < after.all().size(); ++i) names.push_back(after.kind() + " " + after.all()[i].name);
}

}  // namespace

LoadedPlugin load_plugin(const std::string& path, Registry& registry) {
  std::error_code ec;
  if (!fs::exists(path, ec)) input_error(path, "cannot load plugin: no such file");
  if (fs::is_directory(path, ec)) input_error(path, "cannot load plugin: is a directory (MIMIC_PLUGIN_PATH takes directories)");
  // A bare file name would make dlopen search the system library path instead of this file.
  const std::string file = path.find('/') == std::string::npos ? "./" + path : path;

  dlerror();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    input_error(path, std::string("cannot load plugin: ") + (why ? why : "dlopen failed"));
  }
  // Until the plugin has registered, nothing refers to its code and a refused library is
  // unloaded. From then on it stays loaded (no dlclose): the registry holds its factories, and
  // the strategies they make run its code.
  const auto refuse = [&](const std::string& problem) {
    dlclose(handle);
    input_error(path, problem);
  };
  using Entry = const PluginInfo* (*)();
  void* sym = dlsym(handle, MIMIC_PLUGIN_ENTRY_POINT);
  if (!sym)
    refuse("not a mimic plugin: it has no " MIMIC_PLUGIN_ENTRY_POINT
           "() entry point (define one with MIMIC_PLUGIN, see mimic/plugin.hpp)");
  const PluginInfo* info = reinterpret_cast<Entry>(sym)();
  if (!info) refuse(MIMIC_PLUGIN_ENTRY_POINT "() returned null");
  if (info->abi_version != MIMIC_PLUGIN_ABI_VERSION)
    refuse("plugin built for plugin ABI version " + std::to_string(info->abi_version) + ", this mimic speaks version " +
           std::to_string(MIMIC_PLUGIN_ABI_VERSION) + ": rebuild the plugin against this mimic's headers");
  LoadedPlugin loaded{path, info->name ? info->name : "", info->version ? info->version : "", {}};
  if (!info->register_strategies) refuse("plugin '" + loaded.name + "' has no register function");

  // The plugin registers into a copy of the registry, so that it sees the built-in strategies and
  // those of earlier plugins (to wrap one, say), and the copy replaces the registry only once
  // every one of its strategies is in: a plugin is registered whole or not at all.
  Registry trial = registry;
  try {
    info->register_strategies(trial);
  } catch (const InputError& e) {  // a taken name ("... is already registered"), a bad spec
    input_error(path, e.what());
  } catch (const std::exception& e) {
    input_error(path, "plugin '" + loaded.name + "' failed to register: " + e.what());
  } catch (...) {
    input_error(path, "plugin '" + loaded.name + "' failed to register: unknown exception");
  }
  added(trial.correspondence, registry.correspondence.all().size(), loaded.strategies);
  added(trial.filter, registry.filter.all().size(), loaded.strategies);
  added(trial.deformation, registry.deformation.all().size(), loaded.strategies);
  added(trial.transfer, registry.transfer.all().size(), loaded.strategies);
  registry = std::move(trial);
  return loaded;
}

std::vector<std::string> plugin_path_libraries(const std::string& list) {
  std::vector<std::string> libs;
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find(':', begin);
    if (end == std::string::npos) end = list.size();
    const std::string entry = list.substr(begin, end - begin);
    begin = end + 1;
    if (entry.empty()) continue;
    std::error_code ec;
    if (fs::is_directory(entry, ec)) {
      std::vector<std::string> found;
      for (const auto& f : fs::directory_iterator(entry, ec))
        if (f.path().extension() == ".so" && !f.is_directory(ec)) found.push_back(f.path().string());
      if (ec) input_error("MIMIC_PLUGIN_PATH", "cannot read directory '" + entry + "': " + ec.message());
      std::sort(found.begin(), found.end());
      libs.insert(libs.end(), found.begin(), found.end());
    } else if (fs::exists(entry, ec)) {
      libs.push_back(entry);
    } else {
      input_error("MIMIC_PLUGIN_PATH", "'" + entry + "': no such file or directory");
    }
  }
  return libs;
}

}  // namespace mimic
