cmake_minimum_required(VERSION 3.25)
# C as well as C++: Debian's VTK links VTK::mpi -> MPI::MPI_C.
project(radsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(RADSIM_BUILD_TESTS "Build the test suite" ON)
option(RADSIM_BUILD_BENCH "Build the ray-tracer microbenchmarks (Google Benchmark)" ON)
option(RADSIM_WITH_VIEWER "Build the VTK writers and viewer" ON)
option(RADSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(RADSIM_NATIVE_ISA "Compile hot code for x86-64-v2 (SSE4.2)" ON)
option(RADSIM_FUZZ "Build the libFuzzer harnesses only (needs clang)" OFF)
# The Python module (python/): not in sanitizer builds, whose shared object
# Python could not load without preloading the sanitizers' runtime.
option(RADSIM_WITH_PYTHON "Build the Python module (pybind11)" ON)
if(RADSIM_WITH_PYTHON AND NOT RADSIM_SANITIZE AND NOT RADSIM_FUZZ)
  # The libraries are linked into the module's shared object as well.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Find OpenMesh, TBB and Eigen in CONFIG mode before CGAL: CGAL's own Find
# modules shadow them and its FindOpenMesh fails on Debian.
find_package(OpenMesh CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB CONFIG REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)  # <camera>.exr (core/exr_image.cpp only)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
# The sun's position (core/solar_position.cpp): Debian's libnova-dev, no CMake config.
find_library(NOVA_LIBRARY nova REQUIRED)
find_path(NOVA_INCLUDE_DIR libnova/solar.h REQUIRED)
include_directories(SYSTEM ${NOVA_INCLUDE_DIR})

add_library(radsim_warnings INTERFACE)
target_compile_options(radsim_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)
add_library(radsim_isa INTERFACE)
if(RADSIM_NATIVE_ISA AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(radsim_isa INTERFACE -march=x86-64-v2)
endif()
# UBSan's vptr check is off: CGAL's arrangement iterators downcast face
# handles by design (Arrangement_2_iterators.h), which it reports in every run.
# Invariant checks (core/check.h) in debug and sanitizer builds.
if(RADSIM_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_compile_definitions(RADSIM_DCHECKS)
endif()
if(RADSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include_directories(${CMAKE_CURRENT_SOURCE_DIR})
if(RADSIM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(core)
  add_subdirectory(meshing)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(core)
add_subdirectory(meshing)
add_subdirectory(solvers)
if(RADSIM_WITH_VIEWER)
  find_package(MPI REQUIRED COMPONENTS C CXX)
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOImage
               RenderingCore RenderingOpenGL2 InteractionStyle RenderingFreeType
               RenderingAnnotation InteractionWidgets
               ChartsCore ViewsContext2D RenderingContextOpenGL2)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/CMakeLists.txt)
    add_subdirectory(viewer)
  endif()
endif()
add_subdirectory(pipeline)
add_subdirectory(cli)
add_subdirectory(bench)
if(RADSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(RADSIM_WITH_PYTHON AND NOT RADSIM_SANITIZE)
  add_subdirectory(python)
endif()
