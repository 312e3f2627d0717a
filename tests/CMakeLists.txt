# liekit unit tests. Test sources are listed explicitly (no glob); each entry is
# skipped until its file exists, so the list can be written ahead of the code.

find_package(GTest REQUIRED)
include(GoogleTest)

# Reference data shared between the project's repos (NIST problems, pose
# graphs, ...). Tests that need it skip themselves when the folder is absent.
set(LIEKIT_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder with the shared test data (tests needing it skip when it is missing)")

# The unit-test executables.  The `default` preset (GCC, what a Debian user compiles) leaves
# them to the `unit` preset (Clang), which compiles them in 0.6 to 0.7 of GCC's CPU time;
# ./scripts/test.sh runs both (docs/architecture.md).
option(LIEKIT_UNIT_TESTS "Build the unit-test executables" ON)
# The test of the install and of a downstream project (install_downstream), in the build that
# compiles with the users' compiler.
option(LIEKIT_INSTALL_TEST "Test the install with a downstream project" ON)
# The unit preset runs beside the sanitizer build, which builds every test file, with the shorter
# lists and runs of LIEKIT_TEST_LITE.  With this option a test file that reads neither
# LIEKIT_TEST_LITE nor test_kit.hpp's group lists (the same tests in both builds) is left to the
# sanitizer build (./scripts/test.sh runs both; CMake checks each file's text when it
# configures), and the others take the groups and degrees the sanitizer build leaves out
# (LIEKIT_TEST_REST), so that the two builds run each once.
option(LIEKIT_TESTS_BESIDE_SANITIZERS
       "Build only the test files whose tests the sanitizer build shortens (preset unit)" OFF)

# These compile at -O0 where LIEKIT_TESTS_SOME_O0 asks (the unit and sanitizer presets): they
# are the dearest to compile and the quickest to run (under a minute and a half of tests each at
# -O0 under the sanitizers; the unit preset adds tests_spline, whose test_bspline.cpp Clang
# compiles in 61 s at -O0 against 270 s at -O1; docs/architecture.md).
set(LIEKIT_O0_TESTS "tests_core;tests_ceres;tests_optim;test_qp"
    CACHE STRING "Test executables compiled at -O0 with LIEKIT_TESTS_SOME_O0")
option(LIEKIT_TESTS_SOME_O0 "Compile the executables of LIEKIT_O0_TESTS at -O0" ${LIEKIT_SANITIZE})

# The tests of a Release build compile at -O1 -fstrict-aliasing rather than -O3 (the aliasing
# rule is -O2's, kept so that the tests see the aliasing assumptions users' builds make):
# test_groups.cpp takes 168 s at -O2 against 294 s at -O3 and 152 s at -O1; test_bundle.cpp
# 82 s at -O2 against 65 s at -O1 (CPU seconds, side by side); docs/architecture.md.  -O3 code
# is still built and run: the benchmarks and examples compile at -O3 and run in ctest as smoke
# tests.
option(LIEKIT_TESTS_O1 "Compile the tests at -O1 -fstrict-aliasing in Release builds (build time)"
       ON)

# One test executable per component, built from that component's test files.  In the unit and
# sanitizer presets (Clang) the files of an executable compile as unity units of up to eight
# files, four in the core (LIEKIT_TEST_UNITY): the code the files share (the groups, the solvers,
# gtest) costs more than the files' own, and one unit instantiates it once.  Clang at -O0
# compiled tests_optim in 0.374 of the CPU time of its files one by one, at -O1 tests_posegraph
# in 0.436 (docs/architecture.md).  Elsewhere (GCC at -O1 and above) the files compile one by
# one: there the cost is in the inlining at each call, which a unit does not share.  Each test
# file keeps its helpers in a namespace named after it, so that the files of a unit do not
# collide.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR LIEKIT_SANITIZE)
  set(_liekit_test_unity_default ON)
else()
  set(_liekit_test_unity_default OFF)
endif()
option(LIEKIT_TEST_UNITY "Compile the test files of an executable as unity units"
       ${_liekit_test_unity_default})

# liekit_add_test(<name> [GMOCK] [SOURCES <file>...] [LIBRARIES <lib>...]
#                 [INCLUDE_DIRECTORIES <dir>...] [UNITY_BATCH <n>] [SPLIT_BY_SCALAR <file>...])
#   Builds the SOURCES (default <name>.cpp; missing files are skipped, so a list can be
#   written ahead of the code) against liekit::liekit and GTest::gtest_main (and GTest::gmock
#   with GMOCK), and registers each gtest case with CTest as <name>.<Suite>.<Case>.  With
#   LIEKIT_TEST_UNITY, UNITY_BATCH files (default 8) make a unit: fewer where the files are
#   large, for the memory of two units compiling at once.  SPLIT_BY_SCALAR: files of SOURCES
#   whose typed suites run over test_kit's AllGroups compile as two units, the double groups and
#   the float groups (LIEKIT_TEST_DOUBLE_HALF / LIEKIT_TEST_FLOAT_HALF; not in a unity build):
#   GCC's time for a unit grows faster than the number of groups in it (test_groups.cpp
#   at -O2: 247 s in one unit, 111 s + 101 s in two; docs/architecture.md).  UNSANITIZED: an
#   executable the sanitizer build does not make, which keeps all its files and lists.
function(liekit_add_test name)
  if(NOT LIEKIT_UNIT_TESTS)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 1 arg
    "GMOCK;UNSANITIZED" "UNITY_BATCH" "SOURCES;LIBRARIES;INCLUDE_DIRECTORIES;SPLIT_BY_SCALAR")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "liekit_add_test(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(arg_UNSANITIZED AND LIEKIT_SANITIZE)
    return()
  endif()
  if(NOT arg_SOURCES)
    set(arg_SOURCES ${name}.cpp)
  endif()
  set(sources "")
  foreach(source IN LISTS arg_SOURCES)
    if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
      continue()
    endif()
    if(LIEKIT_TESTS_BESIDE_SANITIZERS AND NOT arg_UNSANITIZED)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
      file(READ "${CMAKE_CURRENT_SOURCE_DIR}/${source}" text)
      if(NOT text MATCHES "LIEKIT_TEST_LITE|AllGroups|DoubleGroups")
        continue()
      endif()
    endif()
    # a unity build shares the files' common code instead
    if(LIEKIT_TEST_UNITY OR NOT source IN_LIST arg_SPLIT_BY_SCALAR)
      list(APPEND sources ${source})
      continue()
    endif()
    get_filename_component(stem "${source}" NAME_WE)
    foreach(half DOUBLE FLOAT)
      string(TOLOWER "${half}" suffix)
      set(unit "${CMAKE_CURRENT_BINARY_DIR}/${name}_${stem}_${suffix}.cpp")
      file(CONFIGURE OUTPUT "${unit}" CONTENT
        "// Generated by tests/CMakeLists.txt: the ${suffix} groups of ${source}.\n#define LIEKIT_TEST_${half}_HALF 1\n#include \"${CMAKE_CURRENT_SOURCE_DIR}/${source}\"\n")
      set_source_files_properties("${unit}" PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
      list(APPEND sources "${unit}")
    endforeach()
  endforeach()
  if(NOT sources)
    return()
  endif()

  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE liekit::liekit GTest::gtest_main ${arg_LIBRARIES})
  if(arg_GMOCK)
    target_link_libraries(${name} PRIVATE GTest::gmock)
  endif()
  target_include_directories(${name} PRIVATE ${arg_INCLUDE_DIRECTORIES})
  target_compile_definitions(${name} PRIVATE
    LIEKIT_SHARED_DATA_DIR="${LIEKIT_SHARED_DATA_DIR}")
  if(LIEKIT_TEST_UNITY)
    if(NOT arg_UNITY_BATCH)
      set(arg_UNITY_BATCH 8)
    endif()
    set_target_properties(${name} PROPERTIES
      UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${arg_UNITY_BATCH})
  endif()
  if(LIEKIT_SANITIZE)
    # the shorter typed-test lists of test_kit.hpp (the Release build runs the full ones)
    target_compile_definitions(${name} PRIVATE LIEKIT_TEST_LITE=1)
  elseif(LIEKIT_TESTS_BESIDE_SANITIZERS AND NOT arg_UNSANITIZED)
    # the rest of those lists
    target_compile_definitions(${name} PRIVATE LIEKIT_TEST_REST=1)
  endif()
  # after the build type's flags on the command line, so they win
  if(LIEKIT_TESTS_SOME_O0 AND name IN_LIST LIEKIT_O0_TESTS)
    target_compile_options(${name} PRIVATE -O0)
  elseif(LIEKIT_TESTS_O1)
    target_compile_options(${name} PRIVATE "$<$<CONFIG:Release>:-O1;-fstrict-aliasing>")
  endif()
  liekit_target_defaults(${name})

  # PRE_TEST: the test list is read when ctest runs, not as a build step, so a
  # test binary that fails to start (e.g. under a sanitizer) is reported as a
  # failing test instead of breaking the build.
  # `ctest -R tests_posegraph` selects an executable.
  gtest_discover_tests(${name}
    TEST_PREFIX "${name}."
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS unit TIMEOUT 600)
endfunction()

set(_liekit_benchmarks_dir "${PROJECT_SOURCE_DIR}/benchmarks")  # shared readers and scenarios
set(_liekit_with_ceres OFF)
if(TARGET liekit::ceres)
  set(_liekit_with_ceres ON)
endif()
# The test files that need Ceres (ceres::Jet residuals, the Ceres manifolds) are left out of
# their executables without it.
macro(liekit_ceres_sources var)
  if(_liekit_with_ceres)
    list(APPEND ${var} ${ARGN})
  endif()
endmacro()

# Executables are defined largest first: ninja starts them in this order, so the longest units
# do not finish alone on one core.

# --- ceres: group operations over ceres::Jet, the manifolds and costs, NIST models,
# linearization by ceres::Jet
if(_liekit_with_ceres)
  liekit_add_test(tests_ceres GMOCK SOURCES test_jet.cpp test_ceres.cpp test_nist_data.cpp
    test_linearization.cpp
    LIBRARIES liekit::ceres INCLUDE_DIRECTORIES ${_liekit_benchmarks_dir})
endif()

# --- core: groups, Jacobians, Map, Bundle, numerics --------------------------------------
liekit_add_test(tests_core SOURCES
  test_groups.cpp test_numerics.cpp test_conversions.cpp test_sek3.cpp test_sgal3.cpp test_sim3.cpp
  test_jacobians.cpp test_numerical_diff.cpp test_map.cpp test_bundle.cpp
  SPLIT_BY_SCALAR test_groups.cpp test_jacobians.cpp
  UNITY_BATCH 4)
# The long-double references of the group operations, on their own: slow at -O0 (the SE3 series
# took 99 s of tests there, Clang), so never in LIEKIT_O0_TESTS, and in an executable of their
# own, since the linker keeps one copy of each inline function and may pick another file's -O0 one.
# Not in the sanitizer build: the code of tests_core's groups, over long double.
liekit_add_test(test_accuracy UNSANITIZED)

# --- propagation: ODEs on groups, Gaussians and their propagation -------------------------
liekit_add_test(tests_propagation SOURCES test_ode.cpp test_gaussian.cpp)

# --- optim: dense and sparse LM, problems over groups, losses, covariances, NIST ----------
set(_optim test_lm_dense.cpp)
liekit_ceres_sources(_optim test_optim_problem.cpp test_lm_sparse.cpp test_optim_groups.cpp
  test_loss.cpp test_covariance.cpp test_nist_solve.cpp)
liekit_add_test(tests_optim SOURCES ${_optim} LIBRARIES liekit::optim
  INCLUDE_DIRECTORIES ${_liekit_benchmarks_dir})
if(_liekit_with_ceres AND TARGET tests_optim)
  target_link_libraries(tests_optim PRIVATE liekit::ceres)
  # The sparse LM tests on the Eigen SimplicialLDLT fallback, as built without SuiteSparse
  # (not in the sanitizer build: the same code paths as tests_optim but the factorization).
  if(LIEKIT_OPTIM_CHOLMOD)
    liekit_add_test(test_lm_sparse_eigen UNSANITIZED SOURCES test_lm_sparse.cpp
      LIBRARIES liekit::ceres)
  endif()
endif()
# The ADMM QP (optim/qp.hpp) on its own: it redefines eigen_assert to count heap allocations.
liekit_add_test(test_qp LIBRARIES liekit::optim)

# --- spline: B-splines, Bezier curves, fitting, splines over ceres::Jet -------------------
set(_spline test_bspline.cpp test_bezier.cpp test_spline_fit.cpp)
liekit_ceres_sources(_spline test_spline_jet.cpp)
liekit_add_test(tests_spline SOURCES ${_spline} LIBRARIES liekit::spline)
if(_liekit_with_ceres AND TARGET tests_spline)
  target_link_libraries(tests_spline PRIVATE liekit::ceres)
endif()

# --- control: system models, geometric PD and attitude controllers, quadrotor, MPC -------
liekit_add_test(tests_control SOURCES
  test_control_models.cpp test_pd_control.cpp test_attitude_control.cpp test_quadrotor.cpp
  test_mpc.cpp
  LIBRARIES liekit::control INCLUDE_DIRECTORIES ${_liekit_benchmarks_dir})

# --- posegraph: g2o files, synthetic graphs, initialization, factors, solves --------------
set(_posegraph test_g2o.cpp test_g2o_fuzz.cpp test_posegraph_synthetic.cpp
  test_posegraph_init.cpp test_posegraph_factors.cpp)
liekit_ceres_sources(_posegraph test_posegraph_solve.cpp test_marginalization.cpp)
liekit_add_test(tests_posegraph SOURCES ${_posegraph} LIBRARIES liekit::posegraph
  INCLUDE_DIRECTORIES "${CMAKE_CURRENT_SOURCE_DIR}")
if(TARGET tests_posegraph)
  target_compile_definitions(tests_posegraph PRIVATE
    LIEKIT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  if(_liekit_with_ceres)
    target_link_libraries(tests_posegraph PRIVATE liekit::ceres)
  endif()
endif()
# The libFuzzer target (clang only; hour-long runs outside CI: docs/posegraph.md).
option(LIEKIT_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
if(LIEKIT_BUILD_FUZZERS)
  add_executable(fuzz_g2o fuzz/fuzz_g2o.cpp)
  target_link_libraries(fuzz_g2o PRIVATE liekit::posegraph)
  target_compile_options(fuzz_g2o PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
  target_link_options(fuzz_g2o PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

if(_liekit_with_ceres)
  # Fixed-lag smoothing on its own: it is the longest to run under the sanitizers.
  liekit_add_test(test_fixed_lag LIBRARIES liekit::posegraph liekit::ceres)

  # --- estimation: attitude filters on BROAD data (skip without ../shared), preintegration
  liekit_add_test(tests_estimation SOURCES test_attitude.cpp test_preintegration.cpp
    LIBRARIES liekit::estimation liekit::ceres INCLUDE_DIRECTORIES ${_liekit_benchmarks_dir})
  # The ESKF on its own.
  liekit_add_test(test_eskf LIBRARIES liekit::estimation
    INCLUDE_DIRECTORIES ${_liekit_benchmarks_dir})

else()
  message(STATUS "liekit: skipping the tests that need Ceres Solver 2.1 (not found)")
endif()

# --- layers: which headers may include which (docs/architecture.md) ----------------------
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME check_layers
    COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/check_layers.py"
            "${PROJECT_SOURCE_DIR}")
  add_test(NAME check_layers_self_test
    COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/check_layers.py" --self-test)
  set_tests_properties(check_layers check_layers_self_test PROPERTIES LABELS layers TIMEOUT 60)
else()
  message(STATUS "liekit: skipping check_layers (no Python 3 interpreter)")
endif()

# --- packaging: install, then build and run a downstream project ------------------
# tests/downstream/run.cmake installs this source tree into a prefix under the
# build dir (tests, benchmarks and examples off) and checks that find_package()
# and its components behave. Generator and compiler are passed through.
set(_liekit_expect_ceres OFF)
if(TARGET liekit::ceres)
  set(_liekit_expect_ceres ON)
endif()
# Packaging is checked by the Release build of the users' compiler; the sanitizer build
# (LIEKIT_SANITIZE) and the unit preset skip it.
if(LIEKIT_INSTALL_TEST AND NOT LIEKIT_SANITIZE)
  add_test(NAME install_downstream
    COMMAND "${CMAKE_COMMAND}"
      "-DLIEKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_downstream"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      "-DGENERATOR_PLATFORM=${CMAKE_GENERATOR_PLATFORM}"
      "-DGENERATOR_TOOLSET=${CMAKE_GENERATOR_TOOLSET}"
      "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DBUILD_TYPE=$<CONFIG>"
      "-DEigen3_DIR=${Eigen3_DIR}"
      "-DCeres_DIR=${Ceres_DIR}"
      "-DEXPECT_CERES=${_liekit_expect_ceres}"
      "-DWITH_CERES=${LIEKIT_WITH_CERES}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.cmake")
  # COST: ctest -j starts it first, so that its builds overlap the unit tests, not follow them.
  set_tests_properties(install_downstream PROPERTIES LABELS install TIMEOUT 900 COST 1000)
endif()
