// `mimic list`: every registered strategy with its parameters, straight from the registry, so
// this documentation cannot drift from the code.
#include <iostream>

#include "commands.hpp"

namespace mimic::cli {

namespace {

template <class T>
void print_family(const Family<T>& f, const std::string& only) {
  if (!only.empty() && only != f.kind()) return;
  std::cout << f.kind() << ":\n";
  for (const auto& s : f.all()) {
    std::cout << "  " << s.name << "  " << s.summary << "\n";
    for (const auto& p : s.params) {
      std::string type = to_string(p.type);
      if (p.type == ParamType::Choice) {
        type.clear();
        for (const auto& c : p.choices) type += (type.empty() ? "" : "|") + c;
      }
      std::cout << "      " << p.name << " (" << type << ", default " << p.default_value << "): " << p.help << "\n";
    }
  }
  std::cout << "\n";
}

}  // namespace

Command add_list(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("list", "list every strategy and its parameters");
  auto family = std::make_shared<std::string>();
  cmd->add_option("family", *family, "only this family")
      ->check(CLI::IsMember({"correspondence", "filter", "deformation", "transfer"}));
  return {cmd, [&g, family] {
    print_family(g.registry.correspondence, *family);
    print_family(g.registry.filter, *family);
    print_family(g.registry.deformation, *family);
    print_family(g.registry.transfer, *family);
    std::cout << "Use a strategy as name or name:key=value,key=value, e.g. --deform laplacian:weight=10\n";
    return 0;
  }};
}

}  // namespace mimic::cli
