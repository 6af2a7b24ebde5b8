/* ----------------------------------------------------------------------
   dmpvalve - unit tests: in-process LAMMPS instance
------------------------------------------------------------------------- */

#include "lammps_fixture.h"

#include "atom.h"
#include "force.h"
#include "input.h"
#include "modify.h"

#include <mpi.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>

using namespace LAMMPS_NS;

namespace DMPTest {

const char *const SPH_STATE_FIX = "fix dmp_sph_state all property/atom d_rho d_drho d2_vest 3";

static bool verbose()
{
  const char *env = getenv("DMPTEST_VERBOSE");
  return env && strcmp(env, "1") == 0;
}

/* ---------------------------------------------------------------------- */

LammpsInstance::LammpsInstance()
{
  const char *args[] = {"dmptest", "-log", "none", "-echo", "none", "-screen", "none", "-nocite"};
  int argc = sizeof(args) / sizeof(args[0]);
  lmp = new LAMMPS(argc, (char **) args, MPI_COMM_WORLD);
  if (verbose()) {
    lmp->screen = stderr;
    lmp->input->one("echo screen");
  }
  // the styles go into the instance's style maps; without this,
  // pair_style dmp/sph is an unknown style. Other dmpvalve styles may be
  // registered as well, so check for the two these tests use by name.
  const int n = dmpvalve_register(lmp);
  EXPECT_GE(n, 2);
  EXPECT_EQ(lmp->force->pair_map->count("dmp/sph"), 1u) << "pair_style dmp/sph not registered";
  EXPECT_EQ(lmp->modify->fix_map->count("dmp/sph"), 1u) << "fix dmp/sph not registered";
}

LammpsInstance::~LammpsInstance()
{
  // LAMMPS closes a screen that is not stdout; stderr must stay open
  if (lmp->screen == stderr) lmp->screen = nullptr;
  delete lmp;
}

void LammpsInstance::command(const std::string &line)
{
  lmp->input->one(line);
}

void LammpsInstance::commands(const std::vector<std::string> &lines)
{
  for (const auto &line : lines) lmp->input->one(line);
}

void LammpsInstance::commands_or_exit(const std::vector<std::string> &lines)
{
  try {
    commands(lines);
  } catch (std::exception &e) {
    // LAMMPS has written "ERROR: ..." to the screen already; the text is
    // repeated in case the screen was not routed to stderr
    fprintf(stderr, "%s\n", e.what());
    fflush(stderr);
    exit(1);
  }
}

void LammpsInstance::messages_to_stderr()
{
  lmp->screen = stderr;
}

double *LammpsInstance::dvector(const char *name) const
{
  int flag = -1, cols = -1;
  const int index = lmp->atom->find_custom(name, flag, cols);
  if (index < 0 || flag != 1 || cols != 0) return nullptr;
  return lmp->atom->dvector[index];
}

double **LammpsInstance::darray(const char *name) const
{
  int flag = -1, cols = -1;
  const int index = lmp->atom->find_custom(name, flag, cols);
  if (index < 0 || flag != 1 || cols == 0) return nullptr;
  return lmp->atom->darray[index];
}

void LammpsInstance::set_state(const StateFn &fn)
{
  double *rho = dvector("rho");
  ASSERT_NE(rho, nullptr) << "no d_rho: the fix property/atom line is missing";
  Atom *atom = lmp->atom;
  for (int i = 0; i < atom->nlocal; i++) fn(atom->tag[i], atom->type[i], rho[i], atom->v[i]);
}

ResultByTag LammpsInstance::results() const
{
  ResultByTag out;
  const double *drho = dvector("drho");
  EXPECT_NE(drho, nullptr) << "no d_drho: the fix property/atom line is missing";
  if (!drho) return out;
  const Atom *atom = lmp->atom;
  for (int i = 0; i < atom->nlocal; i++) {
    AtomResult r;
    for (int d = 0; d < 3; d++) {
      r.x[d] = atom->x[i][d];
      r.f[d] = atom->f[i][d];
    }
    r.drho = drho[i];
    out[atom->tag[i]] = r;
  }
  return out;
}

/* ----------------------------------------------------------------------
   splitmix64 of (tag, channel), mapped to [-1, 1]
------------------------------------------------------------------------- */

double hash_unit(tagint tag, int channel)
{
  uint64_t z =
      (uint64_t) tag * 0x9E3779B97F4A7C15ULL + (uint64_t) (channel + 1) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z = z ^ (z >> 31);
  return 2.0 * ((double) (z >> 11) / 9007199254740992.0) - 1.0;
}

/* ---------------------------------------------------------------------- */

void LammpsTest::SetUp()
{
  inst.reset(new LammpsInstance());
  lmp = inst->lmp;
}

void LammpsTest::TearDown()
{
  inst.reset();
  lmp = nullptr;
}

/* ---------------------------------------------------------------------- */

int run_all_tests(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
#ifdef GTEST_FLAG_SET
  GTEST_FLAG_SET(death_test_style, "threadsafe");
#else
  ::testing::GTEST_FLAG(death_test_style) = "threadsafe";
#endif
  const int rc = RUN_ALL_TESTS();
  MPI_Finalize();
  return rc;
}

}    // namespace DMPTest
