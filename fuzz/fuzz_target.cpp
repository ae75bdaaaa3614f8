// One libFuzzer entry point per target in targets.hpp; CMake compiles this file once per
// target with MIMIC_FUZZ_TARGET set to its name.
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mimic::fuzz::MIMIC_FUZZ_TARGET(data, size);
  return 0;
}
