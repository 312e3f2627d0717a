# cmake -P script behind the CTest test `install_downstream`.
#
# 1. configure, build and install this source tree (tests, benchmarks and
#    examples off) into ${WORK_DIR}/prefix;
# 2. check the installed package files;
# 3. configure, build and run tests/downstream against that prefix with
#    find_package(liekit 0.1 REQUIRED COMPONENTS <every component>), then configure it
#    with no component and with the components that bring others;
# 4. check the failures: an unknown component (tests/downstream/badcomponent),
#    an incompatible version, and the ceres component without Ceres.
#
# Inputs (-D): LIEKIT_SOURCE_DIR, WORK_DIR, GENERATOR, and optionally
# GENERATOR_PLATFORM, GENERATOR_TOOLSET, MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE,
# Eigen3_DIR, Ceres_DIR, WITH_CERES, EXPECT_CERES.

cmake_minimum_required(VERSION 3.21)

foreach(var LIEKIT_SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
if(NOT DEFINED WITH_CERES)
  set(WITH_CERES ON)
endif()

set(prefix "${WORK_DIR}/prefix")
string(REGEX REPLACE "([][+.*?()^$|\\{}])" "\\\\\\1" prefix_re "${prefix}")
set(downstream_src "${LIEKIT_SOURCE_DIR}/tests/downstream")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# Arguments every configure below shares: same generator, compiler, build type.
set(common_args -G "${GENERATOR}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
if(GENERATOR_PLATFORM)
  list(APPEND common_args -A "${GENERATOR_PLATFORM}")
endif()
if(GENERATOR_TOOLSET)
  list(APPEND common_args -T "${GENERATOR_TOOLSET}")
endif()
if(MAKE_PROGRAM)
  list(APPEND common_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_COMPILER)
  list(APPEND common_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
foreach(dir Eigen3_DIR Ceres_DIR)
  if(${dir} AND NOT "${${dir}}" MATCHES "NOTFOUND$")
    list(APPEND common_args "-D${dir}=${${dir}}")
  endif()
endforeach()

# step(<name> [EXPECT_FAIL] [MATCH <regex>]... [REJECT <regex>]... COMMAND <cmd>...)
#   Runs <cmd>, saves its output to ${WORK_DIR}/<name>.log, and stops the script
#   with FATAL_ERROR when the exit status is not the expected one or the output
#   lacks a MATCH / contains a REJECT regex.
function(step name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "EXPECT_FAIL" "" "MATCH;REJECT;COMMAND")
  message(STATUS "install_downstream: ${name}")
  execute_process(COMMAND ${arg_COMMAND}
    RESULT_VARIABLE rc
    OUTPUT_VARIABLE out
    ERROR_VARIABLE out)
  file(WRITE "${WORK_DIR}/${name}.log" "${out}")
  set(problem "")
  if(arg_EXPECT_FAIL AND rc EQUAL 0)
    set(problem "succeeded but was expected to fail")
  elseif(NOT arg_EXPECT_FAIL AND NOT rc EQUAL 0)
    set(problem "failed (exit status: ${rc})")
  endif()
  # CMake wraps long messages: match against the output with each run of
  # whitespace folded into one space.
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${out}")
  foreach(re IN LISTS arg_MATCH)
    if(NOT problem AND NOT flat MATCHES "${re}")
      set(problem "output lacks /${re}/")
    endif()
  endforeach()
  foreach(re IN LISTS arg_REJECT)
    if(NOT problem AND flat MATCHES "${re}")
      set(problem "output contains /${re}/")
    endif()
  endforeach()
  if(problem)
    string(REPLACE ";" " " cmd "${arg_COMMAND}")
    message(FATAL_ERROR "install_downstream: step '${name}' ${problem}\n"
                        "command: ${cmd}\n"
                        "---- output (${WORK_DIR}/${name}.log) ----\n${out}")
  endif()
endfunction()

# Path of executable <name> built in <dir> (single- or multi-config generator).
function(find_built_program out dir name)
  set(suffix "")
  if(CMAKE_HOST_WIN32)
    set(suffix ".exe")
  endif()
  foreach(candidate "${dir}/${name}${suffix}" "${dir}/${BUILD_TYPE}/${name}${suffix}")
    if(EXISTS "${candidate}")
      set(${out} "${candidate}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "install_downstream: no program '${name}' in ${dir}")
endfunction()

# Configure tests/downstream in ${WORK_DIR}/<tag>; with RUN, build it and run <programs>.
function(downstream tag)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "ARGS;RUN")
  set(bin "${WORK_DIR}/${tag}")
  step(${tag}-configure
    MATCH "downstream: found liekit 0\\.1\\.0 in ${prefix_re}/"
    COMMAND "${CMAKE_COMMAND}" -S "${downstream_src}" -B "${bin}" ${common_args}
            "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF ${arg_ARGS})
  if(NOT arg_RUN)
    return()
  endif()
  step(${tag}-build COMMAND "${CMAKE_COMMAND}" --build "${bin}" --config "${BUILD_TYPE}")
  foreach(program IN LISTS arg_RUN)
    find_built_program(exe "${bin}" ${program})
    step(${tag}-run-${program} MATCH "downstream ok" COMMAND "${exe}")
  endforeach()
endfunction()

# Configure tests/downstream (or <SOURCE>) in ${WORK_DIR}/<tag>; must fail with <MATCH>.
function(downstream_must_fail tag)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "SOURCE" "ARGS;MATCH")
  if(NOT arg_SOURCE)
    set(arg_SOURCE "${downstream_src}")
  endif()
  step(${tag} EXPECT_FAIL MATCH ${arg_MATCH} REJECT "BUG:"
    COMMAND "${CMAKE_COMMAND}" -S "${arg_SOURCE}" -B "${WORK_DIR}/${tag}" ${common_args}
            "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF ${arg_ARGS})
endfunction()

# --- 1. install ---------------------------------------------------------------
step(liekit-configure
  COMMAND "${CMAKE_COMMAND}" -S "${LIEKIT_SOURCE_DIR}" -B "${WORK_DIR}/liekit-build"
          ${common_args} "-DCMAKE_INSTALL_PREFIX=${prefix}"
          -DLIEKIT_BUILD_TESTS=OFF -DLIEKIT_BUILD_BENCHMARKS=OFF -DLIEKIT_BUILD_EXAMPLES=OFF
          -DLIEKIT_INSTALL=ON "-DLIEKIT_WITH_CERES=${WITH_CERES}")
step(liekit-build COMMAND "${CMAKE_COMMAND}" --build "${WORK_DIR}/liekit-build" --config "${BUILD_TYPE}")
step(liekit-install
  COMMAND "${CMAKE_COMMAND}" --install "${WORK_DIR}/liekit-build" --config "${BUILD_TYPE}")

# --- 2. installed files ---------------------------------------------------------
set(cmakedir "${prefix}/share/cmake/liekit")
foreach(f "${prefix}/include/liekit/liekit.hpp"
          "${cmakedir}/liekitConfig.cmake"
          "${cmakedir}/liekitConfigVersion.cmake"
          "${cmakedir}/liekitTargets.cmake"
          "${cmakedir}/liekitOptimTargets.cmake"
          "${cmakedir}/liekitGeometryTargets.cmake"
          "${cmakedir}/liekitFindCHOLMOD.cmake")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "install_downstream: ${f} was not installed")
  endif()
endforeach()
if(EXPECT_CERES AND NOT EXISTS "${cmakedir}/liekitCeresTargets.cmake")
  message(FATAL_ERROR "install_downstream: Ceres was found but liekitCeresTargets.cmake was not installed")
elseif(NOT EXPECT_CERES AND EXISTS "${cmakedir}/liekitCeresTargets.cmake")
  message(FATAL_ERROR "install_downstream: liekitCeresTargets.cmake installed although Ceres is off")
endif()

# --- 3. downstream builds -------------------------------------------------------
# One project asks for every component and is built once: app uses liekit::liekit alone,
# app_<c> liekit::<c>.  The components that bring others with them (spline and control bring
# optim) and the plain find_package are then asked for alone, where the configure is the check
# (tests/downstream/CMakeLists.txt stops when a target is missing).
set(components optim spline control)
if(EXPECT_CERES)
  list(PREPEND components ceres)
endif()
set(programs app)
foreach(c IN LISTS components)
  list(APPEND programs app_${c})
endforeach()
string(REPLACE ";" "," components "${components}")
downstream(all ARGS "-DLIEKIT_DOWNSTREAM_COMPONENTS=${components}" RUN ${programs})
downstream(core)
downstream(spline ARGS -DLIEKIT_DOWNSTREAM_COMPONENTS=spline)
downstream(control ARGS -DLIEKIT_DOWNSTREAM_COMPONENTS=control)

# --- 4. expected failures -------------------------------------------------------
downstream_must_fail(badcomponent
  SOURCE "${downstream_src}/badcomponent"
  MATCH "liekit has no component 'nosuch'")
downstream_must_fail(badversion
  ARGS -DLIEKIT_DOWNSTREAM_VERSION=1.0
  MATCH "0\\.1\\.0")
if(EXPECT_CERES)
  downstream_must_fail(ceres-missing
    ARGS -DLIEKIT_DOWNSTREAM_COMPONENTS=ceres -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON
    MATCH "liekit component 'ceres' needs Ceres Solver 2\\.1 or newer \\(Debian: apt-get install libceres-dev\\)")
else()
  downstream_must_fail(ceres-not-built
    ARGS -DLIEKIT_DOWNSTREAM_COMPONENTS=ceres
    MATCH "liekit component 'ceres' was not built")
endif()

message(STATUS "install_downstream: all checks passed (logs in ${WORK_DIR})")
