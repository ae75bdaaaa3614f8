cmake_minimum_required(VERSION 3.20)
project(mimic VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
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
# SuiteSparse 5.12 on Debian ships no CMake package for CHOLMOD: find the libraries by name.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod amd colamd camd ccolamd suitesparseconfig)
  find_library(SS_${lib} ${lib} REQUIRED)
  list(APPEND CHOLMOD_LIBRARIES ${SS_${lib}})
endforeach()

# ---- engine: mesh, target, registry, scheduler, I/O --------------------------
file(GLOB MIMIC_ENGINE_SOURCES CONFIGURE_DEPENDS engine/src/*.cpp)
add_library(mimic_engine ${MIMIC_ENGINE_SOURCES})
target_include_directories(mimic_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/engine/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mimic_engine
  PUBLIC Eigen3::Eigen OpenMeshCore OpenMP::OpenMP_CXX
  PRIVATE flann::flann_cpp nlohmann_json::nlohmann_json PNG::PNG)
target_compile_definitions(mimic_engine PUBLIC _USE_MATH_DEFINES)

# ---- plugins: one file per strategy, a folder per family ---------------------
file(GLOB MIMIC_PLUGIN_SOURCES CONFIGURE_DEPENDS plugins/*.cpp plugins/*/*.cpp)
add_library(mimic_plugins ${MIMIC_PLUGIN_SOURCES})
target_include_directories(mimic_plugins PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/plugins>
  $<INSTALL_INTERFACE:include>)
target_include_directories(mimic_plugins PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(mimic_plugins PUBLIC mimic_engine PRIVATE ${CHOLMOD_LIBRARIES})

# ---- the command line --------------------------------------------------------
file(GLOB MIMIC_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(mimic ${MIMIC_CLI_SOURCES})
target_link_libraries(mimic PRIVATE mimic_plugins CLI11::CLI11 nlohmann_json::nlohmann_json)

# ---- tests -------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
