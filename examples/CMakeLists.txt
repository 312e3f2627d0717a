# liekit examples: small programs a user copies from. Listed explicitly; each
# is skipped until its source exists. Every example is also a CTest test
# (example_<name>) that must exit 0.

# liekit_add_example(<name> [LIBRARIES <lib>...]) -- examples/<name>.cpp
function(liekit_add_example name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBRARIES")
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp")
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE liekit::liekit ${arg_LIBRARIES})
  liekit_target_defaults(${name})
  add_test(NAME example_${name} COMMAND ${name})
  set_tests_properties(example_${name} PROPERTIES LABELS example TIMEOUT 300)
endfunction()

liekit_add_example(tour)
liekit_add_example(spline_fit LIBRARIES liekit::optim)
liekit_add_example(banana)
liekit_add_example(attitude LIBRARIES liekit::estimation)
if(TARGET attitude)  # the BROAD reader and recipe of benchmarks/broad
  target_include_directories(attitude PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
endif()
liekit_add_example(control_quadrotor LIBRARIES liekit::control liekit::spline)
liekit_add_example(control_unicycle LIBRARIES liekit::control)
if(TARGET control_unicycle)  # the figure-eight scenario of benchmarks/control_scenarios.hpp
  target_include_directories(control_unicycle PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
endif()
liekit_add_example(control_attitude LIBRARIES liekit::control)
# Examples that need a component go inside if(TARGET liekit::<component>).
if(TARGET liekit::ceres)
  liekit_add_example(ceres_pose_graph LIBRARIES liekit::ceres)
endif()
