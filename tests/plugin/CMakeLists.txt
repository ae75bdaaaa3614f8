# Plugins from outside (docs/plugins.md): examples/plugin built against this build tree and
# loaded by `mimic`, a staged install it builds against too, and the loader's errors.

# Test-only libraries: a plugin built for another plugin ABI, and a library with no entry point.
add_library(mimic_test_wrong_abi MODULE wrong_abi.cpp)
target_link_libraries(mimic_test_wrong_abi PRIVATE mimic_engine)
add_library(mimic_test_no_entry MODULE no_entry.cpp)

# The example plugin, configured and built on its own with find_package(mimic): against the
# build tree (a fixture for the CLI cases below), and against a staged `cmake --install`.
foreach(mode build-tree install)
  add_test(NAME plugin_example_${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DMIMIC_BUILD=${PROJECT_BINARY_DIR}
      -DSOURCE=${PROJECT_SOURCE_DIR}/examples/plugin -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example-${mode}
      -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/build_example.cmake)
  set_tests_properties(plugin_example_${mode} PROPERTIES TIMEOUT 300)
endforeach()
set_tests_properties(plugin_example_build-tree PROPERTIES FIXTURES_SETUP mimic_example_plugin)

# The CLI cases: doctest, one CTest test each, all needing the example built.
add_executable(mimic_plugin_tests ../main.cpp test_plugin_loading.cpp)
target_link_libraries(mimic_plugin_tests PRIVATE mimic_plugins doctest::doctest nlohmann_json::nlohmann_json)
target_compile_definitions(mimic_plugin_tests PRIVATE
  MIMIC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  MIMIC_EXE="$<TARGET_FILE:mimic>"
  MIMIC_EXAMPLE_PLUGIN="${CMAKE_CURRENT_BINARY_DIR}/example-build-tree/build/${CMAKE_SHARED_MODULE_PREFIX}mimic_example${CMAKE_SHARED_MODULE_SUFFIX}"
  MIMIC_TEST_WRONG_ABI="$<TARGET_FILE:mimic_test_wrong_abi>"
  MIMIC_TEST_NO_ENTRY="$<TARGET_FILE:mimic_test_no_entry>")
add_dependencies(mimic_plugin_tests mimic mimic_test_wrong_abi mimic_test_no_entry)
doctest_discover_tests(mimic_plugin_tests PROPERTIES FIXTURES_REQUIRED mimic_example_plugin)
