# A minimal project that uses an installed liekit the way a user would.
# Driven by tests/downstream/run.cmake (CTest: install_downstream).
cmake_minimum_required(VERSION 3.21)
project(liekit_downstream LANGUAGES CXX)

# Set by run.cmake to exercise components and version checks.
set(LIEKIT_DOWNSTREAM_VERSION "0.1" CACHE STRING "liekit version to request")
set(LIEKIT_DOWNSTREAM_COMPONENTS "" CACHE STRING "liekit components to require (comma-separated)")
string(REPLACE "," ";" components "${LIEKIT_DOWNSTREAM_COMPONENTS}")

if(components)
  find_package(liekit ${LIEKIT_DOWNSTREAM_VERSION} REQUIRED COMPONENTS ${components})
else()
  find_package(liekit ${LIEKIT_DOWNSTREAM_VERSION} REQUIRED)
endif()
message(STATUS "downstream: found liekit ${liekit_VERSION} in ${liekit_DIR}")

add_executable(app main.cpp)
target_link_libraries(app PRIVATE liekit::liekit)

if("ceres" IN_LIST components)
  if(NOT TARGET liekit::ceres)
    message(FATAL_ERROR "downstream: find_package(liekit COMPONENTS ceres) gave no liekit::ceres")
  endif()
  add_executable(app_ceres main_ceres.cpp)
  target_link_libraries(app_ceres PRIVATE liekit::ceres)
endif()

if("optim" IN_LIST components)
  if(NOT TARGET liekit::optim)
    message(FATAL_ERROR "downstream: find_package(liekit COMPONENTS optim) gave no liekit::optim")
  endif()
  add_executable(app_optim main_optim.cpp)
  target_link_libraries(app_optim PRIVATE liekit::optim)
endif()

# spline brings optim with it (the fit uses the sparse LM): ask for spline alone.
if("spline" IN_LIST components)
  if(NOT TARGET liekit::spline OR NOT TARGET liekit::optim)
    message(FATAL_ERROR "downstream: find_package(liekit COMPONENTS spline) gave no liekit::spline/optim")
  endif()
  add_executable(app_spline main_spline.cpp)
  target_link_libraries(app_spline PRIVATE liekit::spline)
endif()

# control brings optim with it: ask for control alone.
if("control" IN_LIST components)
  if(NOT TARGET liekit::control OR NOT TARGET liekit::optim)
    message(FATAL_ERROR "downstream: find_package(liekit COMPONENTS control) gave no liekit::control/optim")
  endif()
  add_executable(app_control main_control.cpp)
  target_link_libraries(app_control PRIVATE liekit::control)
endif()
