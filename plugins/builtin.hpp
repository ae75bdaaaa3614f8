#pragma once
// Registers every built-in strategy. Adding one: write plugins/<family>/<name>.cpp with a
// `StrategyInfo<...> <name>_info()` function, and add one line to builtin.cpp.
#include "mimic/strategy/registry.hpp"

namespace mimic {
void register_builtin_plugins(Registry& registry);
}
