/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
------------------------------------------------------------------------- */

#include "dmp_sph_state.h"

#include "atom.h"
#include "error.h"

using namespace LAMMPS_NS;

static const char *const STATE_FIX_HINT =
    "define them before read_data/create_atoms with 'fix dmp_sph_state all property/atom d_rho "
    "d_drho d2_vest 3' (or 'include inputs/include/sph_state.in')";

static int find_one(LAMMPS *lmp, const char *caller, const char *name, int want_cols)
{
  int flag = -1, cols = -1;
  const int index = lmp->atom->find_custom(name, flag, cols);
  if (index < 0)
    lmp->error->all(FLERR, "{} needs the per-atom SPH property '{}', which is not defined; {}",
                    caller, name, STATE_FIX_HINT);
  if (flag != 1 || cols != want_cols) {
    const std::string want = (want_cols == 0) ? fmt::format("d_{}", name)
                                              : fmt::format("d2_{} {}", name, want_cols);
    lmp->error->all(FLERR,
                    "{} needs per-atom property '{}' as '{}' (floating point, {} columns), but it "
                    "was defined with {} and {} columns; {}",
                    caller, name, want, want_cols, flag ? "d_/d2_" : "i_/i2_", cols,
                    STATE_FIX_HINT);
  }
  return index;
}

DMP::SPHStateIndex DMP::find_sph_state(LAMMPS *lmp, const char *caller)
{
  SPHStateIndex s;
  s.rho = find_one(lmp, caller, "rho", 0);
  s.drho = find_one(lmp, caller, "drho", 0);
  s.vest = find_one(lmp, caller, "vest", 3);
  return s;
}
