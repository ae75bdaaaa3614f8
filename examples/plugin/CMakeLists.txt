# A mimic plugin in its own project: build it against an installed mimic or a build tree,
#   cmake -S . -B build -Dmimic_DIR=/path/to/mimic/build     (or -DCMAKE_PREFIX_PATH=<prefix>)
#   cmake --build build
#   mimic --plugin build/libmimic_example.so list correspondence
cmake_minimum_required(VERSION 3.20)
project(mimic_example_plugin VERSION 1.0 LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(mimic 0.1 REQUIRED)  # mimic::engine: the headers, libmimic_engine and its dependencies

# MODULE: a library to dlopen, not to link. Hidden visibility keeps every symbol inside the
# plugin except the entry point, which MIMIC_PLUGIN exports.
add_library(mimic_example MODULE example_nearest.cpp)
target_link_libraries(mimic_example PRIVATE mimic::engine)
set_target_properties(mimic_example PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(mimic_example PRIVATE EXAMPLE_VERSION="${PROJECT_VERSION}")

# Then `export MIMIC_PLUGIN_PATH=<prefix>/lib/mimic/plugins` loads every plugin installed there.
install(TARGETS mimic_example LIBRARY DESTINATION lib/mimic/plugins)
