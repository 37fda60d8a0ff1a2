# mocap-style: BVH motion capture I/O, features, and adversarial style transfer.
cmake_minimum_required(VERSION 3.16)
project(mocap_style VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOCAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MOCAP_WITH_TORCH "Build libstyle (LibTorch) and the model subcommands" ON)
option(MOCAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOCAP_WERROR "Treat warnings as errors" ON)
option(MOCAP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# For this machine's CPU only (-march=native), project-wide: Eigen's inline templates are shared
# between translation units, so mixing instruction sets between them would break the one
# definition rule. Off by default so that binaries run on any x86-64. LibTorch's own kernels
# choose their instruction set at run time whatever this says (docs/scaling.md, "A native build").
option(MOCAP_NATIVE "Compile for this machine's CPU (-march=native); the binaries are not portable" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Sanitize)
include(Dependencies)
if(MOCAP_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's own AVX-512 intrinsics (_mm256_undefined_pd, inlined into Eigen's reductions) trip
  # -Wmaybe-uninitialized, GCC bug 105593; the portable build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

add_subdirectory(libmocap)
if(MOCAP_WITH_TORCH)
  add_subdirectory(libstyle)
endif()
add_subdirectory(apps/mocap)
add_subdirectory(apps/python)
if(MOCAP_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(bench)
if(MOCAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
