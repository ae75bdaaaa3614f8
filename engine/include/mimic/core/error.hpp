#pragma once
// core: the vocabulary every room shares: value types, errors, strategy parameters.
// Errors that reach the user. InputError means "your input or usage is wrong" (exit 2);
// anything else escaping to main is an internal failure (exit 1).
#include <stdexcept>
#include <string>

namespace mimic {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws InputError("<file>: <problem>"), the one shape every bad-input message takes.
[[noreturn]] inline void input_error(const std::string& file, const std::string& problem) {
  throw InputError(file.empty() ? problem : file + ": " + problem);
}

}  // namespace mimic
