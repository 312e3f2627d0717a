# Asking an installed liekit for a component it does not have must fail.
# Driven by tests/downstream/run.cmake, which expects this configure to fail
# with liekit's "has no component" message and without any "BUG:" line.
cmake_minimum_required(VERSION 3.21)
project(liekit_badcomponent LANGUAGES CXX)

# As an optional component an unknown name is reported as not found, and
# liekit itself is still found.
find_package(liekit 0.1 QUIET OPTIONAL_COMPONENTS nosuch)
if(NOT liekit_FOUND OR liekit_nosuch_FOUND)
  message(FATAL_ERROR "badcomponent: BUG: OPTIONAL_COMPONENTS nosuch gave "
                      "liekit_FOUND='${liekit_FOUND}' liekit_nosuch_FOUND='${liekit_nosuch_FOUND}'")
endif()

# As a (non-REQUIRED) component it makes liekit not found.
find_package(liekit 0.1 QUIET COMPONENTS nosuch)
if(liekit_FOUND)
  message(FATAL_ERROR "badcomponent: BUG: find_package(liekit COMPONENTS nosuch) set liekit_FOUND")
endif()

# With REQUIRED it stops the configure with liekit's message.
find_package(liekit 0.1 REQUIRED COMPONENTS nosuch)
message(FATAL_ERROR "badcomponent: BUG: find_package(liekit REQUIRED COMPONENTS nosuch) returned")
