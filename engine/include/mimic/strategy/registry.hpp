#pragma once
// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// Strategy registries: a stable name -> summary, documented parameters and a factory.
// Built-in strategies are registered explicitly by mimic::register_builtin_plugins (no static
// self-registration, which silently loses plugins in static links).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/error.hpp"
#include "mimic/core/params.hpp"
#include "mimic/strategy/detector.hpp"
#include "mimic/strategy/strategy.hpp"

namespace mimic {

template <class T>
struct StrategyInfo {
  std::string name;
  std::string summary;
  std::vector<ParamSpec> params;
  std::function<std::unique_ptr<T>(const Params&)> make;
};

template <class T>
class Family {
 public:
  explicit Family(std::string kind) : kind_(std::move(kind)) {}

  const std::string& kind() const { return kind_; }
  const std::vector<StrategyInfo<T>>& all() const { return infos_; }

  void add(StrategyInfo<T> info) {
    if (find(info.name)) throw InputError(kind_ + " strategy '" + info.name + "' is already registered");
    infos_.push_back(std::move(info));
  }
  const StrategyInfo<T>* find(const std::string& name) const {
    for (const auto& i : infos_)
      if (i.name == name) return &i;
    return nullptr;
  }
  const StrategyInfo<T>& get(const std::string& name) const {
    if (const auto* i = find(name)) return *i;
    std::string valid;
    for (const auto& i : infos_) valid += (valid.empty() ? "" : ", ") + i.name;
    throw InputError("unknown " + kind_ + " strategy '" + name + "' (valid: " + valid + ")");
  }
  std::unique_ptr<T> create(const StrategySpec& spec) const {
    const auto& info = get(spec.name);
    return info.make(Params(info.name, info.params, spec.params));
  }

 private:
  std::string kind_;
  std::vector<StrategyInfo<T>> infos_;
};

struct Registry {
  Family<Correspondence> correspondence{"correspondence"};
  Family<PairFilter> filter{"filter"};
  Family<Deformation> deformation{"deformation"};
  Family<Transfer> transfer{"transfer"};
  Family<Detector> detector{"detector"};
};

}  // namespace mimic
