cmake_minimum_required(VERSION 3.21)

project(liekit
  VERSION 0.1.0
  DESCRIPTION "Header-only C++20 Lie groups for estimation and optimisation"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(liekitHelpers)

# ------------------------------------------------------------------------------
# Options. Everything that builds the project's own programs defaults to ON only
# when liekit is the top-level project, so add_subdirectory()/FetchContent users
# get the library targets and nothing else.
# ------------------------------------------------------------------------------
find_package(benchmark QUIET)
set(_liekit_bench_default OFF)
if(PROJECT_IS_TOP_LEVEL AND benchmark_FOUND)
  set(_liekit_bench_default ON)
endif()

option(LIEKIT_BUILD_TESTS "Build the liekit unit tests" ${PROJECT_IS_TOP_LEVEL})
option(LIEKIT_BUILD_BENCHMARKS "Build the liekit benchmarks (needs Google Benchmark)"
       ${_liekit_bench_default})
option(LIEKIT_BUILD_EXAMPLES "Build the liekit examples" ${PROJECT_IS_TOP_LEVEL})
option(LIEKIT_INSTALL "Generate the install rules and package config" ${PROJECT_IS_TOP_LEVEL})
option(LIEKIT_WITH_CERES "Provide the 'ceres' component when Ceres Solver is found" ON)
option(LIEKIT_WITH_SUITESPARSE "Use SuiteSparse CHOLMOD in the 'optim' component when found" ON)
# The three below only change the flags of liekit's own tests, benchmarks and
# examples (see cmake/liekitHelpers.cmake); they never reach liekit's users.
option(LIEKIT_WERROR "Treat warnings as errors in liekit's own targets" OFF)
option(LIEKIT_SANITIZE "Build liekit's own targets with ASan + UBSan" OFF)
option(LIEKIT_COVERAGE "Build liekit's own targets with coverage instrumentation" OFF)

# ------------------------------------------------------------------------------
# Core: header-only, Eigen only.
# ------------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(liekit INTERFACE)
add_library(liekit::liekit ALIAS liekit)
set_target_properties(liekit PROPERTIES EXPORT_NAME liekit)
target_compile_features(liekit INTERFACE cxx_std_20)
target_include_directories(liekit INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(liekit INTERFACE Eigen3::Eigen)

# ------------------------------------------------------------------------------
# Optional components. Each one is an INTERFACE target liekit_<name> with the
# alias liekit::<name>, created only when its dependencies are found, and
# exported in its own file liekit<Name>Targets.cmake (see the install section
# below and cmake/liekitConfig.cmake.in, which must learn every new name).
# ------------------------------------------------------------------------------
set(LIEKIT_COMPONENTS "")   # components actually built in this configuration

# --- ceres: Ceres manifolds and Jet support (include/liekit/ceres.hpp) --------
if(LIEKIT_WITH_CERES)
  find_package(Ceres 2.1 QUIET)
endif()
if(LIEKIT_WITH_CERES AND Ceres_FOUND)
  add_library(liekit_ceres INTERFACE)
  add_library(liekit::ceres ALIAS liekit_ceres)
  set_target_properties(liekit_ceres PROPERTIES EXPORT_NAME ceres)
  target_link_libraries(liekit_ceres INTERFACE liekit::liekit Ceres::ceres)
  list(APPEND LIEKIT_COMPONENTS ceres)
  message(STATUS "liekit: component 'ceres' enabled (Ceres ${Ceres_VERSION})")
elseif(NOT LIEKIT_WITH_CERES)
  message(STATUS "liekit: component 'ceres' disabled (LIEKIT_WITH_CERES=OFF)")
else()
  message(STATUS "liekit: component 'ceres' disabled (Ceres Solver 2.1 not found)")
endif()

# --- optim: Levenberg-Marquardt, dense and sparse (include/liekit/optim/) -----
# Always built: the dense solver and Eigen's SimplicialLDLT need Eigen only; with SuiteSparse
# the sparse solver and covariance use CHOLMOD (LIEKIT_HAS_CHOLMOD=1).  Threads: the sparse
# solver's SparseOptions::num_threads (std::thread).
find_package(Threads REQUIRED)
add_library(liekit_optim INTERFACE)
add_library(liekit::optim ALIAS liekit_optim)
set_target_properties(liekit_optim PROPERTIES EXPORT_NAME optim)
target_link_libraries(liekit_optim INTERFACE liekit::liekit Threads::Threads)
set(LIEKIT_OPTIM_CHOLMOD OFF)
if(LIEKIT_WITH_SUITESPARSE)
  include(liekitFindCHOLMOD)
  if(liekit_CHOLMOD_FOUND)
    set(LIEKIT_OPTIM_CHOLMOD ON)
    target_link_libraries(liekit_optim INTERFACE liekit::CHOLMOD)
    target_compile_definitions(liekit_optim INTERFACE LIEKIT_HAS_CHOLMOD=1)
  endif()
endif()
list(APPEND LIEKIT_COMPONENTS optim)
if(LIEKIT_OPTIM_CHOLMOD)
  message(STATUS "liekit: component 'optim' enabled (sparse Cholesky: SuiteSparse CHOLMOD)")
else()
  message(STATUS "liekit: component 'optim' enabled (sparse Cholesky: Eigen SimplicialLDLT; "
                 "SuiteSparse CHOLMOD not found or LIEKIT_WITH_SUITESPARSE=OFF)")
endif()

# --- spline, posegraph, estimation, control: header-only, on top of optim ----------
# spline: Bezier and B-splines on groups (evaluation needs the core only; fitting uses the
# sparse LM). posegraph: g2o I/O, factors, initialization, generators, marginalization.
# estimation: IMU models, attitude filters, preintegration factors (include/liekit/estimation/).
# control: geometric PD and attitude controllers, MPC with its ADMM QP (include/liekit/control/).
# The integrators and linearization (ode.hpp, dynamics.hpp) are core.
foreach(_comp spline posegraph estimation control)
  add_library(liekit_${_comp} INTERFACE)
  add_library(liekit::${_comp} ALIAS liekit_${_comp})
  set_target_properties(liekit_${_comp} PROPERTIES EXPORT_NAME ${_comp})
  target_link_libraries(liekit_${_comp} INTERFACE liekit::optim)
  list(APPEND LIEKIT_COMPONENTS ${_comp})
endforeach()
unset(_comp)

# ------------------------------------------------------------------------------
# The project's own programs.
# ------------------------------------------------------------------------------
if(LIEKIT_BUILD_TESTS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt")
  enable_testing()
  add_subdirectory(tests)
endif()

if(LIEKIT_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt")
  enable_testing()
  add_subdirectory(benchmarks)
endif()

if(LIEKIT_BUILD_EXAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
  enable_testing()
  add_subdirectory(examples)
endif()

# ------------------------------------------------------------------------------
# Install and package config.
# ------------------------------------------------------------------------------
if(LIEKIT_INSTALL)
  set(LIEKIT_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/liekit"
      CACHE STRING "Where liekitConfig.cmake is installed, relative to the prefix")

  install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

  install(TARGETS liekit EXPORT liekitTargets)
  install(EXPORT liekitTargets
    NAMESPACE liekit::
    FILE liekitTargets.cmake
    DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")

  # One export file per built component, so the config can load exactly the
  # components a user asks for (and their dependencies) and nothing else.
  if(TARGET liekit_ceres)
    install(TARGETS liekit_ceres EXPORT liekitCeresTargets)
    install(EXPORT liekitCeresTargets
      NAMESPACE liekit::
      FILE liekitCeresTargets.cmake
      DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")
  endif()

  install(TARGETS liekit_optim EXPORT liekitOptimTargets)
  install(EXPORT liekitOptimTargets
    NAMESPACE liekit::
    FILE liekitOptimTargets.cmake
    DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")
  install(FILES cmake/liekitFindCHOLMOD.cmake DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")
  install(TARGETS liekit_spline liekit_posegraph liekit_estimation liekit_control
          EXPORT liekitGeometryTargets)
  install(EXPORT liekitGeometryTargets
    NAMESPACE liekit::
    FILE liekitGeometryTargets.cmake
    DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")

  configure_package_config_file(
    "${CMAKE_CURRENT_SOURCE_DIR}/cmake/liekitConfig.cmake.in"
    "${CMAKE_CURRENT_BINARY_DIR}/liekitConfig.cmake"
    INSTALL_DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")
  write_basic_package_version_file(
    "${CMAKE_CURRENT_BINARY_DIR}/liekitConfigVersion.cmake"
    VERSION "${PROJECT_VERSION}"
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
    "${CMAKE_CURRENT_BINARY_DIR}/liekitConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/liekitConfigVersion.cmake"
    DESTINATION "${LIEKIT_INSTALL_CMAKEDIR}")

  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/LICENSE")
    install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/liekit")
  endif()
endif()
