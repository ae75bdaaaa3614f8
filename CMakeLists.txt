cmake_minimum_required(VERSION 3.20)
project(mimic VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ASan + UBSan over everything this project compiles (scripts/test.sh --sanitize builds this
# into build-asan). No recovery: a sanitizer report fails the test that triggered it.
option(MIMIC_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(MIMIC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# libFuzzer targets under fuzz/ (scripts/fuzz.sh builds them into build-fuzz with clang).
# Everything is compiled with coverage instrumentation and ASan + UBSan, so a finding inside the
# engine is seen where it happens; the normal GCC build is unaffected.
option(MIMIC_FUZZ "build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(MIMIC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MIMIC_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package (scripts/deps.sh installs them); nothing is downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(flann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenMP REQUIRED)
find_package(doctest REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(dlib REQUIRED)
# SuiteSparse 5.12 on Debian ships no CMake package for CHOLMOD: find the libraries by name.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod amd colamd camd ccolamd suitesparseconfig)
  find_library(SS_${lib} ${lib} REQUIRED)
  list(APPEND CHOLMOD_LIBRARIES ${SS_${lib}})
endforeach()

# ---- engine: mesh, target, registry, scheduler, I/O, plugin loader ------------
# A shared library: the mimic program and every plugin it dlopens (docs/plugins.md) must share
# one copy of the engine, with its code, type information and the registry the program passes
# to plugins. A static engine would be copied into each plugin as well.
file(GLOB MIMIC_ENGINE_SOURCES CONFIGURE_DEPENDS engine/src/*/*.cpp)
add_library(mimic_engine SHARED ${MIMIC_ENGINE_SOURCES})
add_library(mimic::engine ALIAS mimic_engine)
set_target_properties(mimic_engine PROPERTIES
  EXPORT_NAME engine
  INSTALL_RPATH_USE_LINK_PATH TRUE
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(mimic_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/engine/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The engine's private headers, by room: "io/report_json.hpp".
target_include_directories(mimic_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/engine/src)
target_compile_features(mimic_engine PUBLIC cxx_std_17)
target_link_libraries(mimic_engine
  PUBLIC Eigen3::Eigen OpenMeshCore OpenMP::OpenMP_CXX
  PRIVATE flann::flann_cpp nlohmann_json::nlohmann_json PNG::PNG TinyGLTF::TinyGLTF ${CMAKE_DL_LIBS})
target_compile_definitions(mimic_engine PUBLIC _USE_MATH_DEFINES)
# Calls inside the engine need not go through the PLT as if a plugin could replace them.
target_compile_options(mimic_engine PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)

# ---- plugins: one file per strategy, a folder per family ---------------------
file(GLOB MIMIC_PLUGIN_SOURCES CONFIGURE_DEPENDS plugins/*.cpp plugins/*/*.cpp)
add_library(mimic_plugins ${MIMIC_PLUGIN_SOURCES})
target_include_directories(mimic_plugins PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/plugins>
  $<INSTALL_INTERFACE:include>)
target_include_directories(mimic_plugins PRIVATE ${CHOLMOD_INCLUDE_DIR})
# dlib: the base-point detector (plugins/detectors/dlib68.cpp, the one file that includes it).
target_link_libraries(mimic_plugins PUBLIC mimic_engine PRIVATE ${CHOLMOD_LIBRARIES} dlib::dlib)

# ---- the command line --------------------------------------------------------
# librsvg renders the SVG pictures to PNG in-process (mimic picture -o x.png).
find_package(PkgConfig REQUIRED)
pkg_check_modules(RSVG REQUIRED librsvg-2.0)
file(GLOB MIMIC_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(mimic ${MIMIC_CLI_SOURCES})
target_link_libraries(mimic PRIVATE mimic_plugins CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(mimic PRIVATE MIMIC_VERSION="${PROJECT_VERSION}")  # mimic --version
# librsvg's headers only: cli/svg_png.cpp opens the library when a PNG is asked for.
target_include_directories(mimic PRIVATE ${RSVG_INCLUDE_DIRS})
# The page `mimic view` writes: viewer/src and three.js (npm, installed by scripts/deps.sh),
# bundled by esbuild into one script and built into mimic, so the page needs no network.
set(MIMIC_VIEWER ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
if(EXISTS ${MIMIC_VIEWER}/node_modules/.bin/esbuild AND EXISTS ${MIMIC_VIEWER}/node_modules/three/package.json)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/viewer_page.cpp
    COMMAND ${MIMIC_VIEWER}/node_modules/.bin/esbuild ${MIMIC_VIEWER}/src/main.js --bundle --minify --format=iife
            --log-level=warning --outfile=${PROJECT_BINARY_DIR}/viewer_bundle.js
    COMMAND ${CMAKE_COMMAND} -DBUNDLE=${PROJECT_BINARY_DIR}/viewer_bundle.js -DPAGE=${MIMIC_VIEWER}/page.html
            -DOUT=${PROJECT_BINARY_DIR}/viewer_page.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_viewer.cmake
    DEPENDS ${MIMIC_VIEWER}/src/main.js ${MIMIC_VIEWER}/page.html ${MIMIC_VIEWER}/package-lock.json
            ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_viewer.cmake
    COMMENT "Bundling the viewer page (three.js)")
  target_sources(mimic PRIVATE ${PROJECT_BINARY_DIR}/viewer_page.cpp)
  target_compile_definitions(mimic PRIVATE MIMIC_HAVE_VIEWER=1)
else()
  message(WARNING "viewer/node_modules is missing (scripts/deps.sh installs it with npm): "
                  "mimic view will say it is not built in")
endif()
# Installed, mimic finds libmimic_engine in ../lib beside it (the build tree uses build paths).
set_target_properties(mimic PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}"
  INSTALL_RPATH_USE_LINK_PATH TRUE)

# ---- install and the CMake package: find_package(mimic) gives mimic::engine ----
# `cmake --install build [--prefix P]` puts bin/mimic, lib/libmimic_engine.so, include/mimic/
# and lib/cmake/mimic/ in place. The build tree is a package too: -Dmimic_DIR=<build dir>.
set(MIMIC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mimic)
install(TARGETS mimic_engine EXPORT mimicTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS mimic RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY engine/include/mimic DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mimicTargets NAMESPACE mimic:: DESTINATION ${MIMIC_CMAKE_DIR})
export(EXPORT mimicTargets NAMESPACE mimic:: FILE ${PROJECT_BINARY_DIR}/mimicTargets.cmake)
file(STRINGS engine/include/mimic/strategy/plugin.hpp MIMIC_PLUGIN_ABI_VERSION
  REGEX "^#define MIMIC_PLUGIN_ABI_VERSION [0-9]+$")
string(REGEX REPLACE "[^0-9]" "" MIMIC_PLUGIN_ABI_VERSION "${MIMIC_PLUGIN_ABI_VERSION}")
# One mimicConfig.cmake serves both: it only finds the public dependencies and includes the
# mimicTargets.cmake beside it.
configure_package_config_file(cmake/mimicConfig.cmake.in ${PROJECT_BINARY_DIR}/mimicConfig.cmake
  INSTALL_DESTINATION ${MIMIC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mimicConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mimicConfig.cmake ${PROJECT_BINARY_DIR}/mimicConfigVersion.cmake
  DESTINATION ${MIMIC_CMAKE_DIR})

if(MIMIC_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- tests -------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
