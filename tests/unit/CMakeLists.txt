# GoogleTest unit tests. They link the style objects with the LAMMPS
# library of the same version as the headers (Debian's liblammps.so by
# default; set LAMMPS_LIBRARY for another tree) and drive LAMMPS in-process.
find_package(GTest REQUIRED)
find_library(LAMMPS_LIBRARY NAMES lammps lammps_mpi
  HINTS "${LAMMPS_SOURCE_DIR}/build" /usr/lib/x86_64-linux-gnu
  DOC "liblammps matching LAMMPS_SOURCE_DIR, for the unit tests")
if(NOT LAMMPS_LIBRARY)
  message(FATAL_ERROR "dmpvalve tests: no liblammps found; install liblammps-dev, set "
                      "LAMMPS_LIBRARY, or configure with -DDMP_BUILD_TESTS=OFF")
endif()

add_executable(test_sph_kernel test_sph_kernel.cpp)
target_include_directories(test_sph_kernel PRIVATE ${CMAKE_SOURCE_DIR}/src-plugin)
target_link_libraries(test_sph_kernel PRIVATE GTest::gtest_main)
add_test(NAME sph_kernel COMMAND test_sph_kernel)

# a test binary test_NAME from test_NAME.cpp that drives LAMMPS in-process with the styles
# compiled in. The error-message tests are death tests: each re-executes the binary
# (threadsafe style, MPI may run threads) and so starts MPI once more, which is where most of
# a binary's time goes (~15 s for pair_dmp_sph, ~9 s for bond_dmp_spring)
function(dmp_lammps_test name)
  add_executable(test_${name} test_${name}.cpp lammps_fixture.cpp
    $<TARGET_OBJECTS:dmpvalve_styles>)
  target_link_libraries(test_${name} PRIVATE dmpvalve_styles ${LAMMPS_LIBRARY} GTest::gtest
    MPI::MPI_C)
  add_test(NAME ${name} COMMAND test_${name})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "OMPI_MCA_plm=isolated;OMPI_MCA_btl_vader_single_copy_mechanism=none"
    TIMEOUT 120)
endfunction()

dmp_lammps_test(pair_dmp_sph)
dmp_lammps_test(bond_dmp_spring)
set_tests_properties(sph_kernel PROPERTIES TIMEOUT 30)
