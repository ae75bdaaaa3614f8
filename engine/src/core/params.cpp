// core: the vocabulary every room shares: value types, errors, strategy parameters.
#include "mimic/core/params.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "mimic/core/error.hpp"

namespace mimic {

std::string to_string(ParamType t) {
  switch (t) {
    case ParamType::Int: return "int";
    case ParamType::Double: return "float";
    case ParamType::Bool: return "bool";
    case ParamType::Choice: return "choice";
    case ParamType::Text: return "text";
  }
  return "?";
}

namespace {

bool parse_double(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0';
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "1" || s == "yes" || s == "on") return out = true, true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return out = false, true;
  return false;
}

void check_value(const std::string& owner, const ParamSpec& spec, const std::string& v) {
  double d;
  bool b;
  bool ok = true;
  std::string want;
  switch (spec.type) {
    // NaN compares false with every bound a strategy checks, so it would pass them all; inf is
    // a real setting (ratio's max_error defaults to it).
    case ParamType::Double: ok = parse_double(v, d) && !std::isnan(d); want = "a number"; break;
    // Bounded before the cast: converting a double out of int's range is undefined.
    case ParamType::Int:
      ok = parse_double(v, d) && std::abs(d) <= std::numeric_limits<int>::max() && d == std::floor(d);
      want = "an integer";
      break;
    case ParamType::Bool: ok = parse_bool(v, b); want = "true or false"; break;
    case ParamType::Choice: {
      ok = false;
      for (const auto& c : spec.choices) {
        ok = ok || c == v;
        want += (want.empty() ? "one of " : ", ") + c;
      }
      break;
    }
    case ParamType::Text: ok = !v.empty(); want = "a non-empty word"; break;
  }
  if (!ok)
    throw InputError(owner + ": parameter '" + spec.name + "' must be " + want + ", got '" + v + "'");
}

}  // namespace

Params::Params(const std::string& owner, const std::vector<ParamSpec>& specs,
               const std::map<std::string, std::string>& given)
    : owner_(owner) {
  for (const auto& s : specs) values_[s.name] = s.default_value;
  for (const auto& [k, v] : given) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == k) spec = &s;
    if (!spec) {
      std::string valid;
      for (const auto& s : specs) valid += (valid.empty() ? "" : ", ") + s.name;
      throw InputError(owner + ": unknown parameter '" + k + "' (valid: " +
                       (valid.empty() ? "none" : valid) + ")");
    }
    check_value(owner, *spec, v);
    values_[k] = v;
  }
}

const std::string& Params::raw(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error(owner_ + ": parameter '" + key + "' is not declared");
  return it->second;
}

double Params::get_double(const std::string& key) const { return std::strtod(raw(key).c_str(), nullptr); }
int Params::get_int(const std::string& key) const { return static_cast<int>(get_double(key)); }
bool Params::get_bool(const std::string& key) const {
  bool b = false;
  parse_bool(raw(key), b);
  return b;
}
const std::string& Params::get_string(const std::string& key) const { return raw(key); }

StrategySpec StrategySpec::parse(const std::string& text) {
  StrategySpec spec;
  const auto colon = text.find(':');
  spec.name = text.substr(0, colon);
  if (spec.name.empty()) throw InputError("strategy spec '" + text + "' has no name");
  if (colon == std::string::npos) return spec;
  std::string rest = text.substr(colon + 1);
  size_t pos = 0;
  while (pos <= rest.size()) {
    const auto comma = rest.find(',', pos);
    const std::string item = rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError("strategy spec '" + text + "': expected key=value, got '" + item + "'");
    spec.params[item.substr(0, eq)] = item.substr(eq + 1);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return spec;
}

std::string StrategySpec::str() const {
  std::string s = name;
  char sep = ':';
  for (const auto& [k, v] : params) {
    s += sep + k + "=" + v;
    sep = ',';
  }
  return s;
}

}  // namespace mimic
