# liekit benchmarks (Google Benchmark). Benchmarks never assert; the CTest
# entries here only prove that each program starts and runs.

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "liekit: benchmarks skipped (Google Benchmark not found)")
  return()
endif()

option(LIEKIT_BENCH_NATIVE "Build the benchmarks with -O3 -march=native" ON)
# A build that checks that the benchmarks compile and run, not one to measure with (preset unit,
# Clang): -O0, which Clang compiles in 0.46 (bench_spline) and 0.82 (posegraph) of its -O1 time
# (docs/architecture.md).  The figures come from scripts/figures.sh's own Release build.
option(LIEKIT_BENCH_SMOKE_BUILD "Build the benchmarks at -O0, to run them as smoke tests only" OFF)

# -O3 -march=native on a benchmark target (LIEKIT_BENCH_NATIVE), or -O0 (LIEKIT_BENCH_SMOKE_BUILD).
function(liekit_native_flags target)
  if(LIEKIT_BENCH_SMOKE_BUILD AND NOT MSVC)
    target_compile_options(${target} PRIVATE -O0)
  elseif(LIEKIT_BENCH_NATIVE AND NOT MSVC)
    target_compile_options(${target} PRIVATE -O3 -march=native)
    # GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h (the _mm512_undefined_*
    # placeholders Eigen's AVX-512 packet code passes to masked intrinsics) once dynamic-size
    # Eigen products are inlined with -march=native on an AVX-512 machine: a false positive.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
endfunction()

# liekit_add_benchmark(<name> [LIBRARIES <lib>...]) -- benchmarks/<name>.cpp
function(liekit_add_benchmark name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBRARIES")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE liekit::liekit benchmark::benchmark ${arg_LIBRARIES})
  liekit_target_defaults(${name})
  liekit_native_flags(${name})
endfunction()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_core.cpp")
  liekit_add_benchmark(bench_core)
  add_test(NAME bench_core_smoke
    COMMAND bench_core --benchmark_min_time=0.001 --benchmark_filter=SO3)
  set_tests_properties(bench_core_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# bench_peers: liekit against Sophus, manif and smooth on the same inputs in one run
# (peer_ratios.py), built when the peers' headers are there (../shared/peers here; a user's
# checkout has none).  Their headers are SYSTEM includes: their warnings are not ours.
set(LIEKIT_PEERS_DIR "${PROJECT_SOURCE_DIR}/../shared/peers"
    CACHE PATH "Folder with the peer libraries' headers (bench_peers is skipped without it)")
if(EXISTS "${LIEKIT_PEERS_DIR}/Sophus/sophus/so3.hpp"
   AND EXISTS "${LIEKIT_PEERS_DIR}/manif/include/manif/manif.h"
   AND EXISTS "${LIEKIT_PEERS_DIR}/smooth/include/smooth/so3.hpp")
  add_executable(bench_peers peers/main.cpp peers/liekit.cpp peers/liekit_new.cpp peers/sophus.cpp peers/sophus_new.cpp
                             peers/manif.cpp peers/manif_new.cpp
                             peers/smooth.cpp)
  target_link_libraries(bench_peers PRIVATE liekit::liekit benchmark::benchmark)
  liekit_target_defaults(bench_peers)
  liekit_native_flags(bench_peers)
  set(_p "${LIEKIT_PEERS_DIR}")
  set_source_files_properties(peers/sophus.cpp peers/sophus_new.cpp PROPERTIES
    COMPILE_OPTIONS "-isystem;${_p}/Sophus" COMPILE_DEFINITIONS SOPHUS_USE_BASIC_LOGGING)
  set_source_files_properties(peers/manif.cpp peers/manif_new.cpp PROPERTIES
    COMPILE_OPTIONS "-isystem;${_p}/manif/include;-isystem;${_p}/manif/external/tl")
  # smooth's build generates smooth/version.hpp (its namespace macros); the headers alone lack it.
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/peers/smooth/version.hpp"
       "#pragma once\n#define SMOOTH_BEGIN_NAMESPACE namespace smooth {\n"
       "#define SMOOTH_END_NAMESPACE }\n")
  set_source_files_properties(peers/smooth.cpp PROPERTIES COMPILE_OPTIONS
    "-isystem;${_p}/smooth/include;-isystem;${CMAKE_CURRENT_BINARY_DIR}/peers")
  add_test(NAME bench_peers_smoke
    COMMAND bench_peers --benchmark_min_time=0.001 --benchmark_filter=SO3/exp)
  set_tests_properties(bench_peers_smoke PROPERTIES LABELS bench TIMEOUT 300)
else()
  message(STATUS "liekit: bench_peers skipped (no peer headers in ${LIEKIT_PEERS_DIR})")
endif()

if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_ceres.cpp")
  liekit_add_benchmark(bench_ceres LIBRARIES liekit::ceres)
  add_test(NAME bench_ceres_smoke
    COMMAND bench_ceres --benchmark_min_time=0.001 --benchmark_filter=residual_block)
  set_tests_properties(bench_ceres_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# nist_lm: NIST StRD problems with the dense LM (optim/lm_dense.hpp), Jacobians by ceres::Jet.
if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/nist_lm.cpp")
  liekit_add_benchmark(nist_lm LIBRARIES liekit::ceres)
  target_include_directories(nist_lm PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # Runs on the shared NIST files when the checkout has them (a user's machine does not).
  set(_nist_dir "${PROJECT_SOURCE_DIR}/../shared/data/nist")
  if(EXISTS "${_nist_dir}/Misra1a.dat")
    add_test(NAME nist_lm_smoke COMMAND nist_lm "${_nist_dir}/Misra1a.dat" "${_nist_dir}/DanWood.dat")
    set_tests_properties(nist_lm_smoke PROPERTIES LABELS bench TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "^.*4 passed, 0 failed")
  endif()
endif()

# nist_compare: the NIST StRD problems with liekit's dense LM, ceres::TinySolver and ceres::Solve
# (LM, DENSE_QR) in one run: a table of LRE, iterations and time, then one benchmark per solve.
if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/nist_compare.cpp")
  liekit_add_benchmark(nist_compare LIBRARIES liekit::ceres)
  target_include_directories(nist_compare PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # The default --nist_dir; without the files there the program reports it and exits 0.
  set(_nist_dir "${PROJECT_SOURCE_DIR}/../shared/data/nist")
  target_compile_definitions(nist_compare PRIVATE "LIEKIT_NIST_DIR=\"${_nist_dir}\"")
  # The avx512fintrin.h false positive of liekit_add_benchmark, here also as -Wuninitialized:
  # TinySolver's LDLT of a fixed 8 x 8 matrix (the Gauss problems) reduces 8-double packets
  # through _mm512_extractf64x4_pd, whose _mm256_undefined_pd placeholder GCC 12 flags.
  if(LIEKIT_BENCH_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(nist_compare PRIVATE -Wno-uninitialized)
  endif()
  if(EXISTS "${_nist_dir}/Misra1a.dat" AND EXISTS "${_nist_dir}/DanWood.dat")
    add_test(NAME nist_compare_smoke
      COMMAND nist_compare --table_only "--nist_dir=${_nist_dir}" --problems=Misra1a,DanWood)
    set_tests_properties(nist_compare_smoke PROPERTIES LABELS bench TIMEOUT 300)
  endif()
endif()

# bench_lm_sparse: liekit's sparse LM (CHOLMOD, Eigen) against Ceres' on pose graphs.
if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_lm_sparse.cpp")
  liekit_add_benchmark(bench_lm_sparse LIBRARIES liekit::ceres liekit::optim)
  add_test(NAME bench_lm_sparse_smoke
    COMMAND bench_lm_sparse --benchmark_min_time=0.001 --benchmark_filter=/1/)
  set_tests_properties(bench_lm_sparse_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# bench_spline: B-spline evaluation in units of one exp of the group (spline_units.py), with the
# ceres::Jet residual beside the analytic one.
if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_spline.cpp")
  liekit_add_benchmark(bench_spline LIBRARIES liekit::ceres)
  add_test(NAME bench_spline_smoke
    COMMAND bench_spline --benchmark_min_time=0.001 --benchmark_filter=SO3/K3)
  set_tests_properties(bench_spline_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# bench_spline_peers: liekit's splines against basalt-headers' So3Spline on the same control points
# and times in one run (spline_peers.py), built when basalt's headers and the Sophus it pins are
# in LIEKIT_PEERS_DIR.  That Sophus only in basalt's unit: it must not meet another Sophus.
if(EXISTS "${LIEKIT_PEERS_DIR}/basalt-headers/include/basalt/spline/so3_spline.h"
   AND EXISTS "${LIEKIT_PEERS_DIR}/Sophus-936265f/sophus/so3.hpp")
  add_executable(bench_spline_peers spline_peers/main.cpp spline_peers/liekit.cpp
                                    spline_peers/basalt.cpp)
  target_link_libraries(bench_spline_peers PRIVATE liekit::liekit benchmark::benchmark)
  liekit_target_defaults(bench_spline_peers)
  liekit_native_flags(bench_spline_peers)
  set_source_files_properties(spline_peers/basalt.cpp PROPERTIES COMPILE_OPTIONS
    "-isystem;${LIEKIT_PEERS_DIR}/basalt-headers/include;-isystem;${LIEKIT_PEERS_DIR}/Sophus-936265f")
  add_test(NAME bench_spline_peers_smoke
    COMMAND bench_spline_peers --benchmark_min_time=0.001 --benchmark_filter=K3/value/)
  set_tests_properties(bench_spline_peers_smoke PROPERTIES LABELS bench TIMEOUT 300)
else()
  message(STATUS "liekit: bench_spline_peers skipped (no basalt-headers and Sophus-936265f in "
                 "${LIEKIT_PEERS_DIR})")
endif()

# posegraph: a g2o file solved by liekit's sparse LM or by Ceres, one JSON line (see its header);
# also writes synthetic graphs.  Smoke test: a generated 2D grid, generated and solved.
if(TARGET liekit::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/posegraph.cpp")
  add_executable(posegraph posegraph.cpp)
  target_link_libraries(posegraph PRIVATE liekit::posegraph liekit::ceres)
  liekit_target_defaults(posegraph)
  liekit_native_flags(posegraph)
  set(_pg "${CMAKE_CURRENT_BINARY_DIR}/posegraph_smoke_grid.g2o")
  add_test(NAME posegraph_generate
    COMMAND posegraph --generate grid --dim 2 --poses 300 --seed 2 --out "${_pg}")
  # The summary of the solve checked by a script: costs finite and falling, convergence reported,
  # from the default (chordal) start and from the file's (--init file).
  add_test(NAME posegraph_smoke
    COMMAND "${CMAKE_COMMAND}" "-DPOSEGRAPH=$<TARGET_FILE:posegraph>" "-DGRAPH=${_pg}"
            -DMAX_ITERATIONS=20 -P "${CMAKE_CURRENT_SOURCE_DIR}/check_posegraph_summary.cmake")
  set_tests_properties(posegraph_generate PROPERTIES LABELS bench TIMEOUT 120
                       FIXTURES_SETUP posegraph_grid)
  add_test(NAME posegraph_smoke_file_init
    COMMAND "${CMAKE_COMMAND}" "-DPOSEGRAPH=$<TARGET_FILE:posegraph>" "-DGRAPH=${_pg}"
            -DMAX_ITERATIONS=20 -DINIT=file
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_posegraph_summary.cmake")
  set_tests_properties(posegraph_smoke posegraph_smoke_file_init PROPERTIES LABELS bench
                       TIMEOUT 120 FIXTURES_REQUIRED posegraph_grid)
endif()
if(TARGET posegraph)
  # A missing file is an error on stderr and a non-zero exit status.
  add_test(NAME posegraph_bad_file COMMAND posegraph "${CMAKE_CURRENT_BINARY_DIR}/no_such_file.g2o")
  set_tests_properties(posegraph_bad_file PROPERTIES LABELS bench TIMEOUT 60 WILL_FAIL TRUE)
endif()

# bench_posegraph_generate: the synthetic pose-graph generators at 2500 poses.
if(TARGET liekit::posegraph AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_posegraph_generate.cpp")
  liekit_add_benchmark(bench_posegraph_generate LIBRARIES liekit::posegraph)
  add_test(NAME bench_posegraph_generate_smoke
    COMMAND bench_posegraph_generate --benchmark_min_time=0.001)
  set_tests_properties(bench_posegraph_generate_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# bench_ode: one integrator step on SO3 / SE3 beside four right-hand-side evaluations.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_ode.cpp")
  liekit_add_benchmark(bench_ode)
  add_test(NAME bench_ode_smoke COMMAND bench_ode --benchmark_min_time=0.001)
  set_tests_properties(bench_ode_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# bench_attitude: attitude filter update cost per IMU sample (Mahony on SO3 and S3, ESKF).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_attitude.cpp")
  liekit_add_benchmark(bench_attitude LIBRARIES liekit::estimation)
  add_test(NAME bench_attitude_smoke COMMAND bench_attitude --benchmark_min_time=0.001)
  set_tests_properties(bench_attitude_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# broad_eval: attitude filters on BROAD CSV trials, one TRIAL line per file and mode (see its
# header); run on the shared trials when the checkout has them.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/broad_eval.cpp")
  liekit_add_benchmark(broad_eval LIBRARIES liekit::estimation)
  target_include_directories(broad_eval PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")  # broad/
  set(_broad_dir "${PROJECT_SOURCE_DIR}/../shared/data/broad")
  if(EXISTS "${_broad_dir}/01_undisturbed_slow_rotation_A.csv")
    add_test(NAME broad_eval_smoke
      COMMAND broad_eval --filter mahony "${_broad_dir}/01_undisturbed_slow_rotation_A.csv")
    set_tests_properties(broad_eval_smoke PROPERTIES LABELS bench TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "TRIAL 01_undisturbed_slow_rotation_A filter mahony mode 9D")
  endif()
  add_test(NAME broad_eval_bad_file COMMAND broad_eval "${CMAKE_CURRENT_BINARY_DIR}/no_such.csv")
  set_tests_properties(broad_eval_bad_file PROPERTIES LABELS bench TIMEOUT 60 WILL_FAIL TRUE)
endif()

# bench_control: MPC solve time per control step (unicycle, quadrotor) with its QP iterations;
# PD, attitude and quadrotor controller cost per call.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_control.cpp")
  liekit_add_benchmark(bench_control LIBRARIES liekit::control)
  add_test(NAME bench_control_smoke COMMAND bench_control --benchmark_min_time=0.001)
  set_tests_properties(bench_control_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()
