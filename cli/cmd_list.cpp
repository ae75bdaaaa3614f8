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

// Each preset with what it expands to, one line of options a user could type instead.
void print_presets() {
  std::cout << "presets (--pipeline NAME; an option given beside it wins over the preset's):\n";
  for (const Preset& p : presets()) {
    std::string role;
    if (p.name == kDefaultPreset) role += " (the default of transfer";
    if (p.name == kTwoFitsDefaultPreset) role += role.empty() ? " (the default of transfer with --target-neutral" : ", also with --target-neutral";
    if (p.name == kSequencePreset) role += role.empty() ? " (the default of sequence" : ", and of sequence";
    if (!role.empty()) role += ")";
    std::cout << "  " << p.name << "  " << p.summary << role << "\n      =";
    for (const auto& [option, value] : preset_options(p)) std::cout << " " << option << (value.empty() ? "" : " " + value);
    std::cout << "\n";
  }
  std::cout << "\n";
}

}  // namespace

Command add_list(CLI::App& app, Globals& g) {
  auto* cmd = app.add_subcommand("list", "list the presets, and every strategy with its parameters");
  auto family = std::make_shared<std::string>();
  cmd->add_option("family", *family, "only this family")
      ->check(CLI::IsMember({"correspondence", "filter", "deformation", "transfer", "detector", "presets"}));
  return {cmd, [&g, family] {
    if (family->empty() || *family == "presets") print_presets();
    print_family(g.registry.correspondence, *family);
    print_family(g.registry.filter, *family);
    print_family(g.registry.deformation, *family);
    print_family(g.registry.transfer, *family);
    print_family(g.registry.detector, *family);
    std::cout << "Use a strategy as name or name:key=value,key=value, e.g. --deform laplacian:weight=10\n";
    return 0;
  }};
}

}  // namespace mimic::cli
