/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - unit tests: an in-process LAMMPS instance with the dmpvalve
   styles registered, and helpers to read per-atom results by atom tag.

   A LAMMPS error ends the process with exit(1) in Debian's liblammps
   (29 Sep 2021, built without exceptions) and throws a LAMMPSException in
   LAMMPS 2025 (always built with them). Tests of error messages therefore
   run as death tests through commands_or_exit(), which turns the exception
   into the same exit(1); messages_to_stderr() lets the ERROR line (written
   to the screen before exit or throw, in both versions) reach the regex
   that gtest matches against the child's stderr. Set DMPTEST_VERBOSE=1 to
   see the LAMMPS screen output of every instance (useful when a setup
   command fails and takes the whole test binary down silently).
------------------------------------------------------------------------- */

#ifndef DMP_TEST_LAMMPS_FIXTURE_H
#define DMP_TEST_LAMMPS_FIXTURE_H

#include "lammps.h"
#include "lmptype.h"

#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

extern "C" int dmpvalve_register(void *lmp);

namespace DMPTest {

// what the pair writes, per atom
struct AtomResult {
  std::array<double, 3> x;
  std::array<double, 3> f;
  double drho;
};
using ResultByTag = std::map<LAMMPS_NS::tagint, AtomResult>;

class LammpsInstance {
 public:
  LammpsInstance();
  ~LammpsInstance();
  LammpsInstance(const LammpsInstance &) = delete;
  LammpsInstance &operator=(const LammpsInstance &) = delete;

  LAMMPS_NS::LAMMPS *lmp;

  void command(const std::string &line);
  void commands(const std::vector<std::string> &lines);
  // the same, but a LAMMPS error thrown as an exception ends the process
  // with exit(1), as an error does where LAMMPS has no exceptions
  void commands_or_exit(const std::vector<std::string> &lines);

  // route LAMMPS screen output (ERROR and WARNING lines) to stderr
  void messages_to_stderr();

  // custom per-atom property by name (d_NAME / d2_NAME), nullptr if absent;
  // the pointers move when atoms are added, so fetch them after create_atoms
  double *dvector(const char *name) const;
  double **darray(const char *name) const;

  // set density and velocity of every owned atom from its tag and type, so
  // that two instances with the same atoms get identical state whatever
  // the order the atoms are stored in
  using StateFn = std::function<void(LAMMPS_NS::tagint tag, int type, double &rho, double *v)>;
  void set_state(const StateFn &fn);

  // positions, forces and drho of the owned atoms, keyed by tag
  ResultByTag results() const;
};

// deterministic value in [-1, 1] from an atom tag and a channel number,
// for reproducible "random" densities and velocities
double hash_unit(LAMMPS_NS::tagint tag, int channel);

// the per-atom SPH state, as every dmp/sph input defines it
extern const char *const SPH_STATE_FIX;

// a gtest fixture holding one instance
class LammpsTest : public ::testing::Test {
 protected:
  std::unique_ptr<LammpsInstance> inst;
  LAMMPS_NS::LAMMPS *lmp = nullptr;

  void SetUp() override;
  void TearDown() override;
  void command(const std::string &line) { inst->command(line); }
  void commands(const std::vector<std::string> &lines) { inst->commands(lines); }
};

// main() of a test binary that drives LAMMPS: MPI around the tests, death tests in the
// "threadsafe" style (MPI may have started threads, so "fast", a fork without exec, is unsafe)
int run_all_tests(int argc, char **argv);

}    // namespace DMPTest

// one statement for EXPECT_EXIT in a LammpsTest: route messages to stderr, then run lines;
// the child must exit with code 1 and print a line that matches regex
#define EXPECT_LAMMPS_ERROR(lines, regex) \
  EXPECT_EXIT(                            \
      {                                   \
        inst->messages_to_stderr();       \
        inst->commands_or_exit(lines);    \
      },                                  \
      ::testing::ExitedWithCode(1), regex)

#endif
