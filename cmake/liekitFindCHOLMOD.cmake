# Finds SuiteSparse CHOLMOD for liekit's optim component and defines the imported target
# liekit::CHOLMOD; sets liekit_CHOLMOD_FOUND.  Used at build time and, installed next to
# liekitConfig.cmake, again when a user asks for the optim component.
#
#   SuiteSparse >= 7 ships a CMake package (SuiteSparse::CHOLMOD); older ones (Debian 12:
#   5.12) only headers (include/suitesparse/cholmod.h) and libcholmod, found here by hand.
if(TARGET liekit::CHOLMOD)
  set(liekit_CHOLMOD_FOUND TRUE)
  return()
endif()

set(liekit_CHOLMOD_FOUND FALSE)
find_package(CHOLMOD CONFIG QUIET)
if(TARGET SuiteSparse::CHOLMOD)
  add_library(liekit::CHOLMOD INTERFACE IMPORTED)
  target_link_libraries(liekit::CHOLMOD INTERFACE SuiteSparse::CHOLMOD)
  set(liekit_CHOLMOD_FOUND TRUE)
  return()
endif()

find_path(LIEKIT_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(LIEKIT_CHOLMOD_LIBRARY NAMES cholmod)
find_library(LIEKIT_SUITESPARSECONFIG_LIBRARY NAMES suitesparseconfig)
mark_as_advanced(LIEKIT_CHOLMOD_INCLUDE_DIR LIEKIT_CHOLMOD_LIBRARY LIEKIT_SUITESPARSECONFIG_LIBRARY)
if(LIEKIT_CHOLMOD_INCLUDE_DIR AND LIEKIT_CHOLMOD_LIBRARY AND LIEKIT_SUITESPARSECONFIG_LIBRARY)
  add_library(liekit::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(liekit::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${LIEKIT_CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${LIEKIT_CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${LIEKIT_SUITESPARSECONFIG_LIBRARY}")
  set(liekit_CHOLMOD_FOUND TRUE)
endif()
