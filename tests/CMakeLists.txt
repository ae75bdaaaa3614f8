# One doctest binary over every tests/test_*.cpp; CTest sees each test case on its own.
file(GLOB MIMIC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(mimic_tests main.cpp ${MIMIC_TEST_SOURCES})
target_link_libraries(mimic_tests PRIVATE mimic_plugins doctest::doctest nlohmann_json::nlohmann_json PNG::PNG)
# The shared data beside the checkout; point it elsewhere to see which tests skip without it.
set(MIMIC_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "shared data the face tests read (data/faces)")
# A test without its data prints this mark and returns (MIMIC_REQUIRE_SHARED, helpers.hpp).
# doctest has no skip, so CTest reads the mark: the test shows as skipped, not passed. The mark
# is matched as a regular expression: keep it to letters, spaces, ',' and ':'.
set(MIMIC_SKIP_MARK "skipped, data absent:")
target_compile_definitions(mimic_tests PRIVATE
  MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MIMIC_SHARED_DIR="${MIMIC_SHARED_DIR}"
  MIMIC_SKIP_MARK="${MIMIC_SKIP_MARK}"
  MIMIC_EXE="$<TARGET_FILE:mimic>"
  MIMIC_VERSION="${PROJECT_VERSION}")
# tests/test_hostile.cpp replays the fuzz targets' seeds and kept findings through fuzz/targets.hpp.
target_include_directories(mimic_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
add_dependencies(mimic_tests mimic)
include(doctest)
doctest_discover_tests(mimic_tests PROPERTIES SKIP_REGULAR_EXPRESSION "${MIMIC_SKIP_MARK}")

# The README's still-image tables against docs/*.json, as CI checks them (scripts/readme_tables.py).
add_test(NAME "readme: its tables are what scripts/readme_tables.py writes, and a drifted figure fails --check"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_tables_test.sh)

# Plugins from outside: examples/plugin built against this build tree and a staged install.
add_subdirectory(plugin)
