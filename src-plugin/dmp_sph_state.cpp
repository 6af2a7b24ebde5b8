/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
------------------------------------------------------------------------- */

#include "dmp_sph_state.h"

#include "fix_dmp_sph.h"

#include "atom.h"
#include "error.h"
#include "modify.h"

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

int DMP::moving_sph_groupbit(LAMMPS *lmp, int *nfix)
{
  int bits = 0, n = 0;
  for (int i = 0; i < lmp->modify->nfix; i++) {
    auto *fix = dynamic_cast<FixDMPSPH *>(lmp->modify->fix[i]);
    if (!fix) continue;
    n++;
    if (!fix->is_stationary()) bits |= fix->groupbit;
  }
  if (nfix) *nfix = n;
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

void DMP::check_masses(LAMMPS *lmp, const char *caller)
{
  Atom *atom = lmp->atom;
  if (atom->rmass_flag) return;
  for (int t = 1; t <= atom->ntypes; t++)
    if (!atom->mass_setflag[t])
      lmp->error->all(FLERR,
                      "{} needs particle masses: type {} has none; set it with 'mass {} <m>' or "
                      "use an atom style with per-atom mass",
                      caller, t, t);
}
