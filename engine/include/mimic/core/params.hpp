#pragma once
// core: the vocabulary every room shares: value types, errors, strategy parameters.
// Typed, documented strategy parameters, parsed from specs like "laplacian:weight=10,stay=0.01".
#include <map>
#include <string>
#include <vector>

namespace mimic {

enum class ParamType { Int, Double, Bool, Choice, Text };  // Text: any word, a file name say

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::string default_value;         // as text, e.g. "10", "true", "target"
  std::string help;                  // one line; say the unit
  std::vector<std::string> choices;  // for ParamType::Choice
};

// Values for one strategy instance: every declared parameter has a value (its default unless set).
class Params {
 public:
  Params() = default;
  // Validates `given` against `specs`; throws InputError naming `owner` and listing valid keys.
  Params(const std::string& owner, const std::vector<ParamSpec>& specs,
         const std::map<std::string, std::string>& given);

  double get_double(const std::string& key) const;
  int get_int(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  const std::string& get_string(const std::string& key) const;
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  const std::string& raw(const std::string& key) const;
  std::string owner_;
  std::map<std::string, std::string> values_;
};

// "name:key=value,key=value" -> name and the key/value map. Throws InputError on bad syntax.
struct StrategySpec {
  std::string name;
  std::map<std::string, std::string> params;
  static StrategySpec parse(const std::string& text);
  std::string str() const;  // canonical text form
};

std::string to_string(ParamType t);

}  // namespace mimic
