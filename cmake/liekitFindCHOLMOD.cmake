# Finds SuiteSparse CHOLMOD for liekit's optim component and defines the imported target
# liekit::CHOLMOD; sets liekit_CHOLMOD_FOUND.  Used at build time and, installed next to
# liekitConfig.cmake, again when a user asks for the optim component.
#
#   SuiteSparse >= 7 ships a CMake package (SuiteSparse::CHOLMOD; Ceres' find module defines a
#   target of that name too); older ones (Debian 12: 5.12) only headers
#   (include/suitesparse/cholmod.h) and libcholmod, found here by hand.
#
#   The BLAS.  CHOLMOD's dgemm_, dsyrk_ and dtrsm_ bind to the first BLAS in the program's
#   lookup order.  Debian's Ceres links ATLAS's libf77blas itself, and with --as-needed (GCC's
#   default on Debian) the system's libblas.so.3 (the Debian alternative: OpenBLAS when
#   installed) is dropped, so ATLAS would run CHOLMOD's supernodal factorization.  libblas is
#   therefore kept a direct dependency, linked where CHOLMOD is.
if(TARGET liekit::CHOLMOD)
  set(liekit_CHOLMOD_FOUND TRUE)
  return()
endif()

set(liekit_CHOLMOD_FOUND FALSE)
if(NOT TARGET SuiteSparse::CHOLMOD)
  find_package(CHOLMOD CONFIG QUIET)
endif()
if(TARGET SuiteSparse::CHOLMOD)
  add_library(liekit::CHOLMOD INTERFACE IMPORTED)
  target_link_libraries(liekit::CHOLMOD INTERFACE SuiteSparse::CHOLMOD)
  set(liekit_CHOLMOD_FOUND TRUE)
else()
  find_path(LIEKIT_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(LIEKIT_CHOLMOD_LIBRARY NAMES cholmod)
  find_library(LIEKIT_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
  mark_as_advanced(LIEKIT_CHOLMOD_INCLUDE_DIR LIEKIT_CHOLMOD_LIBRARY
                   LIEKIT_SUITESPARSECONFIG_LIBRARY)
  if(LIEKIT_CHOLMOD_INCLUDE_DIR AND LIEKIT_CHOLMOD_LIBRARY AND LIEKIT_SUITESPARSECONFIG_LIBRARY)
    add_library(liekit::CHOLMOD UNKNOWN IMPORTED)
    set_target_properties(liekit::CHOLMOD PROPERTIES
      IMPORTED_LOCATION "${LIEKIT_CHOLMOD_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${LIEKIT_CHOLMOD_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${LIEKIT_SUITESPARSECONFIG_LIBRARY}")
    set(liekit_CHOLMOD_FOUND TRUE)
  endif()
endif()

find_library(LIEKIT_BLAS_LIBRARY NAMES blas)
mark_as_advanced(LIEKIT_BLAS_LIBRARY)
if(liekit_CHOLMOD_FOUND AND LIEKIT_BLAS_LIBRARY AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # One flag, so that CMake does not merge the library with Ceres' own libblas entry.
  set_property(TARGET liekit::CHOLMOD APPEND PROPERTY INTERFACE_LINK_LIBRARIES
               "-Wl,--push-state,--no-as-needed,${LIEKIT_BLAS_LIBRARY},--pop-state")
endif()
