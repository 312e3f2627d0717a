# liekit unit tests. Test sources are listed explicitly (no glob); each entry is
# skipped until its file exists, so the list can be written ahead of the code.

find_package(GTest REQUIRED)
include(GoogleTest)

# Reference data shared between the project's repos (NIST problems, pose
# graphs, ...). Tests that need it skip themselves when the folder is absent.
set(LIEKIT_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder with the shared test data (tests needing it skip when it is missing)")

# Under the sanitizers, at -O1 rather than -Og: minutes of run time each at -Og.
set(LIEKIT_SANITIZE_O1_TESTS test_fixed_lag test_eskf)

# The tests of a Release build compile at -O2 rather than -O3: test_groups.cpp, the largest
# unit, takes 168 s at -O2 against 294 s at -O3 (152 s at -O1, which would also drop strict
# aliasing).  -O3 code is still built and run: the benchmarks and examples compile at -O3 and
# run in ctest as smoke tests.
option(LIEKIT_TESTS_O2 "Compile the tests at -O2 in Release builds (build time)" ON)

# liekit_add_test(<name> [GMOCK] [SOURCE <file>] [LIBRARIES <lib>...])
#   Builds tests/<name>.cpp (or SOURCE) against liekit::liekit and GTest::gtest_main (and
#   GTest::gmock with GMOCK), and registers each gtest case with CTest.
function(liekit_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "GMOCK" "SOURCE" "LIBRARIES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "liekit_add_test(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_SOURCE)
    set(arg_SOURCE ${name}.cpp)
  endif()

  add_executable(${name} ${arg_SOURCE})
  target_link_libraries(${name} PRIVATE liekit::liekit GTest::gtest_main ${arg_LIBRARIES})
  if(arg_GMOCK)
    target_link_libraries(${name} PRIVATE GTest::gmock)
  endif()
  target_compile_definitions(${name} PRIVATE
    LIEKIT_SHARED_DATA_DIR="${LIEKIT_SHARED_DATA_DIR}")
  if(LIEKIT_SANITIZE)
    # the shorter typed-test lists of test_kit.hpp (the Release build runs the full ones)
    target_compile_definitions(${name} PRIVATE LIEKIT_TEST_LITE=1)
    # The sanitizer preset compiles at -Og, 1.5x to 2x faster than -O1 (measured on test_bundle
    # and test_covariance), for tests that then run 2x to 2.5x slower; the tests whose run time
    # outweighs their compile time keep -O1 (it comes after -Og on the command line).
    if(name IN_LIST LIEKIT_SANITIZE_O1_TESTS)
      target_compile_options(${name} PRIVATE -O1)
    endif()
  endif()
  if(LIEKIT_TESTS_O2)
    # after CMAKE_CXX_FLAGS_RELEASE on the command line, so it wins
    target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O2>)
  endif()
  liekit_target_defaults(${name})

  # PRE_TEST: the test list is read when ctest runs, not as a build step, so a
  # test binary that fails to start (e.g. under a sanitizer) is reported as a
  # failing test instead of breaking the build.
  # Test names are "<file>.<Suite>.<Case>", so `ctest -R test_groups` selects a file.
  gtest_discover_tests(${name}
    TEST_PREFIX "${name}."
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS unit TIMEOUT 600)
endfunction()

# Add <name> if tests/<name>.cpp exists; extra arguments go to liekit_add_test.
function(liekit_add_test_if_present name)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp")
    liekit_add_test(${name} ${ARGN})
  endif()
endfunction()

# --- core --------------------------------------------------------------------
liekit_add_test_if_present(test_numerics)
liekit_add_test_if_present(test_groups)
liekit_add_test_if_present(test_jacobians)
liekit_add_test_if_present(test_accuracy)
liekit_add_test_if_present(test_conversions)
liekit_add_test_if_present(test_map)
liekit_add_test_if_present(test_bundle)
liekit_add_test_if_present(test_numerical_diff)
liekit_add_test_if_present(test_bspline)
# Dynamics: integrators, Magnus, sensitivity (ode.hpp); linearization (dynamics.hpp);
# Gaussians on groups and their propagation (estimation/gaussian.hpp, core only)
liekit_add_test_if_present(test_ode)
liekit_add_test_if_present(test_gaussian)

# --- optim (dense Levenberg-Marquardt: Eigen only) ----------------------------------
liekit_add_test_if_present(test_lm_dense)
# The ADMM QP (optim/qp.hpp, the MPC's solver)
liekit_add_test_if_present(test_qp LIBRARIES liekit::optim)
# B-spline fitting (spline/fit.hpp) solves with the sparse LM
liekit_add_test_if_present(test_spline_fit LIBRARIES liekit::spline)
liekit_add_test_if_present(test_bezier LIBRARIES liekit::spline)
# Control: the system models, geometric PD and attitude controllers, MPC
liekit_add_test_if_present(test_control_models LIBRARIES liekit::control)
liekit_add_test_if_present(test_pd_control LIBRARIES liekit::control)
liekit_add_test_if_present(test_attitude_control LIBRARIES liekit::control)
liekit_add_test_if_present(test_quadrotor LIBRARIES liekit::control)
liekit_add_test_if_present(test_mpc LIBRARIES liekit::control)
if(TARGET test_mpc)  # the scenarios it shares with bench_control and the unicycle example
  target_include_directories(test_mpc PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
endif()
# Pose graphs: g2o files, synthetic graphs, initialization, SE-Sync objective, factors
liekit_add_test_if_present(test_g2o LIBRARIES liekit::posegraph)
liekit_add_test_if_present(test_g2o_fuzz LIBRARIES liekit::posegraph)
if(TARGET test_g2o_fuzz)
  target_compile_definitions(test_g2o_fuzz PRIVATE
    LIEKIT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  target_include_directories(test_g2o_fuzz PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
endif()
# The libFuzzer target (clang only; hour-long runs outside CI: docs/posegraph.md).
option(LIEKIT_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
if(LIEKIT_BUILD_FUZZERS)
  add_executable(fuzz_g2o fuzz/fuzz_g2o.cpp)
  target_link_libraries(fuzz_g2o PRIVATE liekit::posegraph)
  target_compile_options(fuzz_g2o PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
  target_link_options(fuzz_g2o PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
liekit_add_test_if_present(test_posegraph_synthetic LIBRARIES liekit::posegraph)
liekit_add_test_if_present(test_posegraph_init LIBRARIES liekit::posegraph)
liekit_add_test_if_present(test_posegraph_factors LIBRARIES liekit::posegraph)
# Problems over groups, the sparse LM, covariances (autodiff residuals need ceres/jet.h)
if(TARGET liekit::ceres)
  liekit_add_test_if_present(test_optim_problem LIBRARIES liekit::optim liekit::ceres)
  liekit_add_test_if_present(test_lm_sparse LIBRARIES liekit::optim liekit::ceres)
  # The same tests on the Eigen SimplicialLDLT fallback, as built without SuiteSparse.
  # (not in the sanitizer build: the same code paths as test_lm_sparse but the factorization)
  if(TARGET test_lm_sparse AND LIEKIT_OPTIM_CHOLMOD AND NOT LIEKIT_SANITIZE)
    liekit_add_test(test_lm_sparse_eigen SOURCE test_lm_sparse.cpp LIBRARIES liekit::ceres)
  endif()
  liekit_add_test_if_present(test_optim_groups LIBRARIES liekit::optim liekit::ceres)
  liekit_add_test_if_present(test_loss LIBRARIES liekit::optim liekit::ceres)
  liekit_add_test_if_present(test_marginalization LIBRARIES liekit::posegraph liekit::ceres)
  liekit_add_test_if_present(test_posegraph_solve LIBRARIES liekit::posegraph liekit::ceres)
  liekit_add_test_if_present(test_fixed_lag LIBRARIES liekit::posegraph liekit::ceres)
  liekit_add_test_if_present(test_covariance LIBRARIES liekit::optim liekit::ceres)
  # B-splines over ceres::Jet: tangent and raw-coefficient Jets, under AutoDiffCostFunction
  liekit_add_test_if_present(test_spline_jet LIBRARIES liekit::ceres)
  # Linearization A, B, E analytic, numerical and by ceres::Jet (dynamics.hpp)
  liekit_add_test_if_present(test_linearization LIBRARIES liekit::ceres)
  # Attitude filters on BROAD data (skip without ../shared), IMU preintegration factors
  liekit_add_test_if_present(test_attitude LIBRARIES liekit::estimation)
  liekit_add_test_if_present(test_eskf LIBRARIES liekit::estimation)
  foreach(_broad_test test_attitude test_eskf)  # the BROAD reader and recipes (benchmarks/broad)
    if(TARGET ${_broad_test})
      target_include_directories(${_broad_test} PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
    endif()
  endforeach()
  liekit_add_test_if_present(test_preintegration LIBRARIES liekit::estimation liekit::ceres)
  liekit_add_test_if_present(test_nist_solve LIBRARIES liekit::optim liekit::ceres)
  if(TARGET test_nist_solve)
    target_include_directories(test_nist_solve PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
  endif()
endif()

# --- component ceres -----------------------------------------------------------
if(TARGET liekit::ceres)
  liekit_add_test_if_present(test_jet LIBRARIES liekit::ceres)
  liekit_add_test_if_present(test_ceres GMOCK LIBRARIES liekit::ceres)
  # NIST StRD reader and models (benchmarks/nist), checked with ceres::Jet
  liekit_add_test_if_present(test_nist_data LIBRARIES liekit::ceres)
  if(TARGET test_nist_data)
    target_include_directories(test_nist_data PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
  endif()
else()
  message(STATUS "liekit: skipping test_jet and test_ceres (Ceres Solver 2.1 not found)")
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
# Packaging is checked by the Release build; the sanitizer build (LIEKIT_SANITIZE) skips it.
if(NOT LIEKIT_SANITIZE)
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
  set_tests_properties(install_downstream PROPERTIES LABELS install TIMEOUT 900)
endif()
