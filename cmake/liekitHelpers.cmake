# Helpers for liekit's own targets (tests, benchmarks, examples).
# Nothing here is applied to the liekit / liekit::* library targets: users of
# the library choose their own flags.

include_guard(GLOBAL)

# liekit_target_defaults(<target>)
#   Warnings (always), -Werror (LIEKIT_WERROR), ASan + UBSan (LIEKIT_SANITIZE)
#   and coverage instrumentation (LIEKIT_COVERAGE), all PRIVATE to <target>.
function(liekit_target_defaults target)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "liekit_target_defaults: '${target}' is not a target")
  endif()

  # Plain -std=c++20 rather than gnu++20, so GNU extensions do not slip in.
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)

  if(MSVC)
    target_compile_options(${target} PRIVATE /W4 /permissive- /bigobj)
    if(LIEKIT_WERROR)
      target_compile_options(${target} PRIVATE /WX)
    endif()
    if(LIEKIT_SANITIZE)
      target_compile_options(${target} PRIVATE /fsanitize=address)
    endif()
    if(LIEKIT_COVERAGE)
      message(WARNING "LIEKIT_COVERAGE is only implemented for GCC and Clang")
    endif()
    return()
  endif()

  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # GCC 12 reports -Warray-bounds on Eigen's unaligned 4-float packet loads of fixed-size
  # float 2- and 3-vectors (comma initializers, segment copies) after inlining at -O2/-O3:
  # a false positive of that release, not an out-of-bounds access (ASan runs the same code).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-array-bounds)
  endif()
  if(LIEKIT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()

  if(LIEKIT_SANITIZE)
    set(_san -fsanitize=address,undefined -fno-sanitize-recover=all)
    # UBSan's object-size check looks for accesses past the end of an object, which ASan's
    # redzones find too (on the heap, the stack and globals), and its pointer-overflow check for
    # pointer arithmetic that wraps, whose out-of-bounds access ASan reports; each is about a
    # tenth of a sanitizer unit's compile time (docs/architecture.md).
    target_compile_options(${target} PRIVATE ${_san} -fno-sanitize=object-size,pointer-overflow
                                             -fno-omit-frame-pointer)
    # Under ASan, Eigen switches to its own aligned malloc (it does not trust malloc's alignment
    # when __SANITIZE_ADDRESS__ is set), so an Eigen matrix allocated inside an uninstrumented
    # library (libceres: GradientChecker results) and freed here would be freed the wrong way.
    # glibc's and ASan's malloc both align to 16 bytes, Eigen's default without AVX; Eigen's
    # assertions (on in the asan preset) check it on every allocation.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
    # GCC's sanitizer instrumentation makes -Wmaybe-uninitialized report false positives
    # inside Eigen's assignment loops (GCC's manual advises against -Werror with sanitizers).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
    target_link_options(${target} PRIVATE ${_san})
  endif()

  if(LIEKIT_COVERAGE)
    target_compile_options(${target} PRIVATE --coverage)
    target_link_options(${target} PRIVATE --coverage)
  endif()
endfunction()
