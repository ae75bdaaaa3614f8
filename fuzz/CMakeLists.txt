# libFuzzer targets, one per reader and parser (targets.hpp; scripts/fuzz.sh builds and runs
# them). Only with -DMIMIC_FUZZ=ON and clang: the top-level CMakeLists then compiles everything
# with -fsanitize=fuzzer-no-link,address,undefined, so the engine's code is instrumented too.
foreach(name mesh cloud depth camera base_points spec frame_pattern)
  add_executable(fuzz_${name} fuzz_target.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE MIMIC_FUZZ_TARGET=${name})
  target_link_libraries(fuzz_${name} PRIVATE mimic_plugins)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
