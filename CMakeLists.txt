# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.18)
project(armmon VERSION 0.1.0 LANGUAGES CXX)

# C++17: Boost 1.74's Asio fails to build as C++20 on GCC 12 (design §4b).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(STRICT "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra)
if(STRICT)
  add_compile_options(-Werror)
endif()

find_package(PkgConfig REQUIRED)
# The double-precision Bullet: single precision reads a 20 N press with ~3 N of noise (design §4).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(GUILE REQUIRED IMPORTED_TARGET guile-3.0)
# The sandbox processes' seccomp filter (daemon/server/sandbox_wall.h).
pkg_check_modules(SECCOMP REQUIRED IMPORTED_TARGET libseccomp)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

set(ARMMON_SCHEME_DIR "${CMAKE_SOURCE_DIR}/scheme")
# The modules compiled to Guile bytecode at build time (daemon/CMakeLists.txt, tools/compile-scheme.scm).
set(ARMMON_SCHEME_COMPILED_DIR "${CMAKE_BINARY_DIR}/scheme-compiled")

add_subdirectory(sim)
add_subdirectory(protocol)
add_subdirectory(daemon)

option(ARMMON_FUZZ "Build the libFuzzer target for the S-expression framer (needs clang)" OFF)
if(ARMMON_FUZZ)
  add_subdirectory(protocol/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
