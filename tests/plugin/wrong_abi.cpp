// A test-only plugin built for a plugin ABI this mimic does not speak: the loader must refuse it
// without calling its register function.
#include <stdexcept>

#include "mimic/strategy/plugin.hpp"

static void register_strategies(mimic::Registry&) { throw std::logic_error("the loader called a wrong-ABI plugin"); }

extern "C" MIMIC_PLUGIN_EXPORT const mimic::PluginInfo* mimic_plugin_info() {
  static const mimic::PluginInfo info{MIMIC_PLUGIN_ABI_VERSION + 1, "wrong-abi", "0", register_strategies};
  return &info;
}
