# Configures and builds examples/plugin on its own, with find_package(mimic), as a plugin author
# would. cmake -DMODE=build-tree|install -DMIMIC_BUILD=<mimic build dir> -DSOURCE=<example>
#   -DWORK=<scratch dir> -DGENERATOR=... -DCXX=... -DBUILD_TYPE=... -P build_example.cmake
# build-tree: against -Dmimic_DIR=<mimic build dir>; the CLI cases then load the result.
# install:    `cmake --install` mimic into WORK/stage, build against -DCMAKE_PREFIX_PATH=stage,
#             install the plugin there too, and run the installed mimic with it.
cmake_minimum_required(VERSION 3.20)

function(run)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=MIMIC_PLUGIN_PATH ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}")
  endif()
  set(OUT "${out}" PARENT_SCOPE)
endfunction()

function(expect text)
  string(FIND "${OUT}" "${text}" at)
  if(at LESS 0)
    message(FATAL_ERROR "expected '${text}' in:\n${OUT}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK}")
set(stage "${WORK}/stage")
if(MODE STREQUAL "install")
  run(${CMAKE_COMMAND} --install "${MIMIC_BUILD}" --prefix "${stage}")
  foreach(f bin/mimic include/mimic/strategy/plugin.hpp include/mimic/strategy/registry.hpp)
    if(NOT EXISTS "${stage}/${f}")
      message(FATAL_ERROR "cmake --install did not install ${f}")
    endif()
  endforeach()
  set(package "-DCMAKE_PREFIX_PATH=${stage}")
elseif(MODE STREQUAL "build-tree")
  set(package "-Dmimic_DIR=${MIMIC_BUILD}")
else()
  message(FATAL_ERROR "MODE must be build-tree or install, not '${MODE}'")
endif()

run(${CMAKE_COMMAND} -S "${SOURCE}" -B "${WORK}/build" -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX}"
  "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_INSTALL_PREFIX=${stage}" ${package})
file(STRINGS "${WORK}/build/CMakeCache.txt" found REGEX "^mimic_DIR:")
message(STATUS "example plugin configured with ${found}")
if(MODE STREQUAL "install" AND NOT found MATCHES "${stage}")
  message(FATAL_ERROR "find_package(mimic) found ${found}, not the staged install in ${stage}")
endif()
run(${CMAKE_COMMAND} --build "${WORK}/build")

if(MODE STREQUAL "install")
  # The installed mimic (RPATH $ORIGIN/../lib) with the plugin installed beside it.
  run(${CMAKE_COMMAND} --install "${WORK}/build")
  file(GLOB plugin "${stage}/lib/mimic/plugins/*mimic_example*")
  if(NOT plugin)
    message(FATAL_ERROR "the example's install rule put no plugin in ${stage}/lib/mimic/plugins")
  endif()
  run("${stage}/bin/mimic" --plugin "${plugin}" list correspondence)
  expect("example_nearest")
  expect("ratio")
  run(${CMAKE_COMMAND} -E env "MIMIC_PLUGIN_PATH=${stage}/lib/mimic/plugins" "${stage}/bin/mimic" list correspondence)
  expect("example_nearest")
  message(STATUS "the installed mimic loads the example plugin")
endif()
