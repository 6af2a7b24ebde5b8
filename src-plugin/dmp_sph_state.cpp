/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
------------------------------------------------------------------------- */

#include "dmp_sph_state.h"

#include "dmp_compat.h"
#include "dmp_restart_checks.h"

#include "atom.h"
#include "error.h"
#include "modify.h"

#include <cstring>

using namespace LAMMPS_NS;

// where the state fix goes: after the last create_atoms (LAMMPS 29 Sep 2021 may corrupt
// memory when create_atoms runs after a fix property/atom on several ranks), but before
// read_data, which reads the state's section through it
static const char *const STATE_FIX_HINT =
    "define them with 'fix dmp_sph_state all property/atom d_rho d_drho d2_vest 3' after the "
    "last create_atoms, or before a read_data that reads their section ('read_data FILE fix "
    "dmp_sph_state NULL dmp_sph_state')";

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
  check_restart_state(lmp, caller);
  return s;
}

int DMP::moving_sph_groupbit(LAMMPS *lmp, int *nfix)
{
  // a fix dmp/sph moves its atoms exactly when it is a time integrator (not 'stationary')
  const std::vector<Fix *> fixes = fixes_by_style(lmp->modify, "dmp/sph");
  int bits = 0;
  for (const Fix *fix : fixes)
    if (fix->time_integrate) bits |= fix->groupbit;
  if (nfix) *nfix = (int) fixes.size();
  return bits;
}

void DMP::vest_from_v(Atom *atom, const SPHStateIndex &s, int groupbit)
{
  double **v = atom->v;
  double **vest = state_vest(atom, s);
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (!(mask[i] & groupbit)) {
      vest[i][0] = v[i][0];
      vest[i][1] = v[i][1];
      vest[i][2] = v[i][2];
    }
}

int DMP::pack_rho_vest(Atom *atom, const SPHStateIndex &s, int n, const int *list, double *buf)
{
  const double *rho = state_rho(atom, s);
  double **vest = state_vest(atom, s);
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    buf[m++] = rho[j];
    buf[m++] = vest[j][0];
    buf[m++] = vest[j][1];
    buf[m++] = vest[j][2];
  }
  return m;
}

void DMP::unpack_rho_vest(Atom *atom, const SPHStateIndex &s, int n, int first, const double *buf)
{
  double *rho = state_rho(atom, s);
  double **vest = state_vest(atom, s);
  int m = 0;
  for (int i = first; i < first + n; i++) {
    rho[i] = buf[m++];
    vest[i][0] = buf[m++];
    vest[i][1] = buf[m++];
    vest[i][2] = buf[m++];
  }
}
