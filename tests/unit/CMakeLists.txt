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

add_executable(test_pair_dmp_sph test_pair_dmp_sph.cpp lammps_fixture.cpp
  $<TARGET_OBJECTS:dmpvalve_styles>)
target_link_libraries(test_pair_dmp_sph PRIVATE dmpvalve_styles ${LAMMPS_LIBRARY} GTest::gtest MPI::MPI_C)
add_test(NAME pair_dmp_sph COMMAND test_pair_dmp_sph)
# the error-message tests are death tests: each re-executes the binary
# (threadsafe style, MPI may run threads) and so starts MPI once more,
# which is where most of the ~15 s go
set_tests_properties(pair_dmp_sph PROPERTIES
  ENVIRONMENT "OMPI_MCA_plm=isolated;OMPI_MCA_btl_vader_single_copy_mechanism=none"
  TIMEOUT 120)
set_tests_properties(sph_kernel PROPERTIES TIMEOUT 30)

add_executable(test_bond_dmp_spring test_bond_dmp_spring.cpp lammps_fixture.cpp
  $<TARGET_OBJECTS:dmpvalve_styles>)
target_link_libraries(test_bond_dmp_spring PRIVATE dmpvalve_styles ${LAMMPS_LIBRARY} GTest::gtest MPI::MPI_C)
add_test(NAME bond_dmp_spring COMMAND test_bond_dmp_spring)
# death tests re-execute the binary, as pair_dmp_sph's
set_tests_properties(bond_dmp_spring PROPERTIES
  ENVIRONMENT "OMPI_MCA_plm=isolated;OMPI_MCA_btl_vader_single_copy_mechanism=none"
  TIMEOUT 120)
