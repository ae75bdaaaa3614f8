# One doctest binary over every tests/test_*.cpp; CTest sees each test case on its own.
file(GLOB MIMIC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(mimic_tests main.cpp ${MIMIC_TEST_SOURCES})
target_link_libraries(mimic_tests PRIVATE mimic_plugins doctest::doctest nlohmann_json::nlohmann_json PNG::PNG)
target_compile_definitions(mimic_tests PRIVATE
  MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MIMIC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  MIMIC_EXE="$<TARGET_FILE:mimic>")
add_dependencies(mimic_tests mimic)
include(doctest)
doctest_discover_tests(mimic_tests)

# Plugins from outside: examples/plugin built against this build tree and a staged install.
add_subdirectory(plugin)
