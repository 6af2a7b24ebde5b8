# dmpvalve: Discrete Multiphysics styles for LAMMPS, built as one plugin
# library (build/dmpvalveplugin.so) against the headers of a LAMMPS source
# tree. By default that tree is Debian's source package of the installed
# lammps, fetched by scripts/setup.sh into the cache folder; on a cluster,
# point LAMMPS_SOURCE_DIR at the tree your lmp was built from.
cmake_minimum_required(VERSION 3.16)
project(dmpvalve VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

if(DEFINED ENV{DMPVALVE_CACHE})
  set(_dmp_cache "$ENV{DMPVALVE_CACHE}")
else()
  set(_dmp_cache "$ENV{HOME}/.cache/dmpvalve")
endif()
set(LAMMPS_SOURCE_DIR "${_dmp_cache}/lammps-debian" CACHE PATH
    "LAMMPS source tree (the folder holding src/) whose headers match the lmp that loads the plugin")
set(LAMMPS_SIZES "smallbig" CACHE STRING "LAMMPS integer sizes of the target lmp: smallbig, bigbig or smallsmall")

if(NOT EXISTS "${LAMMPS_SOURCE_DIR}/src/lammps.h" OR NOT EXISTS "${LAMMPS_SOURCE_DIR}/src/version.h")
  message(FATAL_ERROR
    "dmpvalve: no LAMMPS source tree at LAMMPS_SOURCE_DIR='${LAMMPS_SOURCE_DIR}' "
    "(src/lammps.h and src/version.h are missing). Run 'make setup' to fetch Debian's source "
    "package of the installed lammps, or pass -DLAMMPS_SOURCE_DIR=<your LAMMPS tree>.")
endif()

# The C++ standard the tree's headers ask for: LAMMPS since 2023 stops a
# build below C++17 in lmptype.h ("planning to transition to requiring
# C++17"); the 2021 tree needs C++11. -DCMAKE_CXX_STANDARD=N overrides.
if(NOT DEFINED CMAKE_CXX_STANDARD)
  file(STRINGS "${LAMMPS_SOURCE_DIR}/src/lmptype.h" _needs17 REGEX "__cplusplus < 201703L")
  if(_needs17)
    set(CMAKE_CXX_STANDARD 17)
  else()
    set(CMAKE_CXX_STANDARD 11)
  endif()
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
message(STATUS "dmpvalve: C++${CMAKE_CXX_STANDARD} (what the LAMMPS tree's lmptype.h requires)")

# which LAMMPS the headers belong to: recorded in the plugin and in build_info
file(STRINGS "${LAMMPS_SOURCE_DIR}/src/version.h" _ver REGEX "define LAMMPS_VERSION ")
string(REGEX REPLACE ".*\"(.*)\".*" "\\1" LAMMPS_TREE_VERSION "${_ver}")
message(STATUS "dmpvalve: building against LAMMPS '${LAMMPS_TREE_VERSION}' in ${LAMMPS_SOURCE_DIR}")

# interface probes for LAMMPS versions after the 29 Sep 2021 one
file(READ "${LAMMPS_SOURCE_DIR}/src/comm.h" _comm_h)
set(DMP_COMPAT_DEFS "")
if(_comm_h MATCHES "forward_comm\\(class Pair")
  list(APPEND DMP_COMPAT_DEFS DMP_HAVE_FORWARD_COMM_OBJECT)
endif()
file(READ "${LAMMPS_SOURCE_DIR}/src/modify.h" _modify_h)
if(_modify_h MATCHES "get_fix_by_style\\(")
  list(APPEND DMP_COMPAT_DEFS DMP_HAVE_GET_FIX_BY_STYLE)
endif()

find_package(MPI REQUIRED COMPONENTS C)

string(TOUPPER "${LAMMPS_SIZES}" _sizes)
set(DMP_LAMMPS_DEFS LAMMPS_${_sizes} OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX
    DMPVALVE_VERSION="${PROJECT_VERSION}" ${DMP_COMPAT_DEFS})

# the styles, compiled once and used by the plugin and by the unit tests
add_library(dmpvalve_styles OBJECT
  src-plugin/dmpvalve_plugin.cpp
  src-plugin/dmp_sph_state.cpp
  src-plugin/dmp_input_checks.cpp
  src-plugin/dmp_restart_checks.cpp
  src-plugin/dmp_sph_prune.cpp
  src-plugin/dmp_wall_mirror.cpp
  src-plugin/pair_dmp_sph.cpp
  src-plugin/pair_dmp_sph_checks.cpp
  src-plugin/pair_dmp_sph_pack.cpp
  src-plugin/pair_dmp_sph_simd.cpp
  src-plugin/pair_dmp_sph_loop.cpp
  src-plugin/pair_dmp_sph_avx.cpp
  src-plugin/pair_dmp_lj42.cpp
  src-plugin/pair_dmp_fsi.cpp
  src-plugin/fix_dmp_sph.cpp
  src-plugin/fix_dmp_sph_checks.cpp
  src-plugin/fix_dmp_contract.cpp
  src-plugin/fix_dmp_lsm.cpp
  src-plugin/bond_dmp_spring.cpp)
target_include_directories(dmpvalve_styles PUBLIC src-plugin "${LAMMPS_SOURCE_DIR}/src")
target_compile_definitions(dmpvalve_styles PUBLIC ${DMP_LAMMPS_DEFS})
target_link_libraries(dmpvalve_styles PUBLIC MPI::MPI_C)
target_compile_options(dmpvalve_styles PRIVATE -Wall -Wextra -Wno-unused-parameter)
# no math function sets errno here (none is read), so sqrt() compiles to the instruction
# alone: without this flag every square root in a pair loop also carries a test and a call
# for a negative argument (the same results, two instructions more per pair)
target_compile_options(dmpvalve_styles PRIVATE -fno-math-errno)

# The plugin links no LAMMPS library: its LAMMPS symbols resolve against
# the LAMMPS that loads it (Debian's liblammps.so.0, or the shared
# liblammps of a build with PLUGIN: 'plugin load' needs a shared library).
add_library(dmpvalveplugin MODULE $<TARGET_OBJECTS:dmpvalve_styles>)
set_target_properties(dmpvalveplugin PROPERTIES PREFIX "" SUFFIX ".so"
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

file(WRITE "${CMAKE_BINARY_DIR}/dmpvalve_build_info.txt"
  "dmpvalve ${PROJECT_VERSION}\nlammps_version=${LAMMPS_TREE_VERSION}\nlammps_source_dir=${LAMMPS_SOURCE_DIR}\nlammps_sizes=${LAMMPS_SIZES}\ncxx_standard=${CMAKE_CXX_STANDARD}\n")

option(DMP_BUILD_TESTS "Build the GoogleTest unit tests (need liblammps of the same version)" ON)
if(DMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/unit)
endif()
