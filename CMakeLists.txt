# yade-fdem: 2D combined finite-discrete element method as a YADE 2023.02a plugin.
# SPDX-License-Identifier: GPL-2.0-or-later
cmake_minimum_required(VERSION 3.18)
project(yade-fdem LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2 without -DNDEBUG: our kernels keep their cheap sanity asserts in release builds.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

set(YADE_REQUIRED_VERSION "2023.02a")
set(YADE_PYTHON "/usr/bin/python3" CACHE FILEPATH "The python YADE runs on (Debian's)")
set(YADE_LIB_DIR "/usr/lib/x86_64-linux-gnu/yade-double" CACHE PATH "Debian's yade-double libraries")
if(DEFINED ENV{YADE_SOURCE_DIR} AND NOT YADE_SOURCE_DIR)
  set(YADE_SOURCE_DIR "$ENV{YADE_SOURCE_DIR}")
endif()
set(YADE_SOURCE_DIR "/usr/local/src/yade-2023.02a" CACHE PATH "YADE ${YADE_REQUIRED_VERSION} source tree (headers only)")

option(FDEM_BUILD_PLUGIN "Build the YADE plugin (needs YADE and its source tree)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# --- YADE-free kernels: geometry and force math on Eigen types -------------------------------
add_library(fdem_kernels INTERFACE)
target_include_directories(fdem_kernels INTERFACE ${CMAKE_SOURCE_DIR}/pkg/fdem)
target_link_libraries(fdem_kernels INTERFACE Eigen3::Eigen)

# Light Python binding of the kernels, for exact unit tests and micro-benchmarks.
file(GLOB FDEM_KERNEL_BINDINGS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/pkg/fdem/bindings/Bind*.cpp)
pybind11_add_module(_fdem_kernels pkg/fdem/bindings/KernelsModule.cpp ${FDEM_KERNEL_BINDINGS})
target_link_libraries(_fdem_kernels PRIVATE fdem_kernels)
set_target_properties(_fdem_kernels PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/py)

# CGAL's constrained Delaunay mesher, for fdem.mesh.
find_package(CGAL REQUIRED)
pybind11_add_module(_fdem_mesher pkg/fdem/bindings/MesherModule.cpp)
target_include_directories(_fdem_mesher PRIVATE ${CMAKE_SOURCE_DIR}/pkg/fdem)
target_link_libraries(_fdem_mesher PRIVATE CGAL::CGAL Eigen3::Eigen)
set_target_properties(_fdem_mesher PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/py)

# --- The YADE plugin ---------------------------------------------------------------------------
if(FDEM_BUILD_PLUGIN)
  if(NOT EXISTS "${YADE_SOURCE_DIR}/core/Omega.hpp" OR NOT EXISTS "${YADE_SOURCE_DIR}/RELEASE")
    message(FATAL_ERROR "No YADE source tree at YADE_SOURCE_DIR='${YADE_SOURCE_DIR}'.\n"
      "The plugin compiles against YADE ${YADE_REQUIRED_VERSION}'s headers (Debian ships none). "
      "Run scripts/setup (it fetches the tagged release when the network allows), or set "
      "YADE_SOURCE_DIR to an unpacked YADE ${YADE_REQUIRED_VERSION} tree.")
  endif()
  file(STRINGS "${YADE_SOURCE_DIR}/RELEASE" _release LIMIT_COUNT 1)
  string(STRIP "${_release}" _release)
  if(NOT _release STREQUAL "${YADE_REQUIRED_VERSION}")
    message(FATAL_ERROR "YADE source tree '${YADE_SOURCE_DIR}' is version '${_release}', "
      "but the installed YADE is ${YADE_REQUIRED_VERSION}: headers of another version give other class layouts. "
      "Point YADE_SOURCE_DIR at a ${YADE_REQUIRED_VERSION} tree.")
  endif()

  include(cmake/YadeAbi.cmake)
  yade_abi_flags("${YADE_LIB_DIR}/py" YADE_DEFS YADE_OPTS)
  message(STATUS "YADE features: ${YADE_FEATURES}")

  find_package(Boost REQUIRED COMPONENTS python311 serialization log)
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_package(OpenMP REQUIRED)
  find_package(PkgConfig REQUIRED)

  file(GLOB FDEM_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/pkg/fdem/*.cpp)
  add_library(yade_fdem SHARED ${FDEM_PLUGIN_SOURCES})
  # EIGEN_NO_DEBUG: Eigen's own index asserts off (ours stay): with them GCC at -O2 calls Eigen's
  # constant expressions (v * s, Zero()) through the PLT, out of the flattened passes (a few % of a step).
  target_compile_definitions(yade_fdem PRIVATE ${YADE_DEFS} EIGEN_NO_DEBUG)
  target_compile_options(yade_fdem PRIVATE ${YADE_OPTS} -Wall -Wextra -Wno-unused-parameter -Wno-deprecated-copy -Wno-comment)
  target_include_directories(yade_fdem SYSTEM PRIVATE ${YADE_SOURCE_DIR} ${Python3_INCLUDE_DIRS} ${MPI_CXX_INCLUDE_DIRS})
  target_include_directories(yade_fdem PRIVATE ${CMAKE_SOURCE_DIR}/pkg/fdem)
  target_link_libraries(yade_fdem PRIVATE fdem_kernels Boost::python311 Boost::serialization Boost::log
                        OpenMP::OpenMP_CXX
                        "-L${YADE_LIB_DIR}" -l:libyade.so -l:libpkg_common.so -l:libpkg_dem.so)
  set_target_properties(yade_fdem PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
    BUILD_RPATH "${YADE_LIB_DIR}" INSTALL_RPATH "${YADE_LIB_DIR}")
  target_precompile_headers(yade_fdem PRIVATE pkg/fdem/YadePch.hpp)
endif()
