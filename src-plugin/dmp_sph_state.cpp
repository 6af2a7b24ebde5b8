/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
------------------------------------------------------------------------- */

#include "dmp_sph_state.h"

#include "dmp_compat.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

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

bigint DMP::count_in_all_groups(LAMMPS *lmp, int bits)
{
  const int *mask = lmp->atom->mask;
  bigint mine = 0, all = 0;
  for (int i = 0; i < lmp->atom->nlocal; i++)
    if ((mask[i] & bits) == bits) mine++;
  MPI_Allreduce(&mine, &all, 1, MPI_LMP_BIGINT, MPI_SUM, lmp->world);
  return all;
}

/* ----------------------------------------------------------------------
   the restart file's fix lists (Modify keeps them protected until the
   first init consumes them): read through pointers to members, formed in
   a class derived from Modify, which may name them
------------------------------------------------------------------------- */

namespace {
struct RestartLists : public Modify {
  static char **ids(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::id_restart_peratom)
                   : m->*(&RestartLists::id_restart_global);
  }
  static char **styles(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::style_restart_peratom)
                   : m->*(&RestartLists::style_restart_global);
  }
  static int *used(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::used_restart_peratom)
                   : m->*(&RestartLists::used_restart_global);
  }
};
}    // namespace

void DMP::check_restart_state(LAMMPS *lmp, const char *caller)
{
  Modify *modify = lmp->modify;
  const int n = modify->nfix_restart_peratom;
  if (n <= 0) return;
  char **ids = RestartLists::ids(modify, true);
  char **styles = RestartLists::styles(modify, true);
  const int *used = RestartLists::used(modify, true);
  std::string lost;
  for (int i = 0; i < n && lost.empty(); i++)
    if (!used[i] && strcmp(styles[i], "property/atom") == 0) lost = ids[i];
  if (lost.empty()) return;
  // a fix property/atom that no restart entry filled: the state defined anew, under another ID
  std::string fresh;
  for (const Fix *fix : fixes_by_style(modify, "property/atom"))
    if (!fix->restart_reset) {
      fresh = fix->id;
      break;
    }
  if (fresh.empty()) return;
  lmp->error->all(FLERR,
                  "{}: the restart file holds the per-atom values of fix property/atom '{}', "
                  "which no fix of that ID took back, while fix {} defines per-atom properties "
                  "anew, starting from 0: the densities and velocity estimates of the restart "
                  "would be lost. After read_restart, define the SPH state with the ID it had: "
                  "'fix {} all property/atom d_rho d_drho d2_vest 3'",
                  caller, lost, fresh, lost);
}

std::vector<std::string> DMP::restart_global_ids(LAMMPS *lmp, const char *style)
{
  std::vector<std::string> out;
  Modify *modify = lmp->modify;
  const int n = modify->nfix_restart_global;
  if (n <= 0) return out;
  char **ids = RestartLists::ids(modify, false);
  char **styles = RestartLists::styles(modify, false);
  for (int i = 0; i < n; i++)
    if (strcmp(styles[i], style) == 0) out.emplace_back(ids[i]);
  return out;
}

void DMP::check_restart_ids(LAMMPS *lmp, Fix *self, std::vector<std::string> &ids, const char *what)
{
  if (ids.empty()) return;
  const std::vector<Fix *> same_style = fixes_by_style(lmp->modify, self->style);
  for (const std::string &id : ids) {
    bool found = false;
    for (const Fix *fix : same_style) found = found || (id == fix->id);
    if (!found)
      lmp->error->all(FLERR,
                      "fix {} {}: the restart file holds the state of fix {} ({}: {}), but "
                      "this input defines no fix {} {}, so it would be lost; after read_restart "
                      "define the fix again with its old ID, 'fix {} GROUP {} ...'",
                      self->id, self->style, id, self->style, what, id, self->style, id,
                      self->style);
  }
  ids.clear();
}

void DMP::check_force_units(LAMMPS *lmp, const char *caller)
{
  const double ftm2v = lmp->force->ftm2v;
  if (ftm2v != 1.0)
    lmp->error->all(FLERR,
                    "{} computes its forces as mass*distance/time^2, without unit conversion, "
                    "and that is not the force unit of 'units {}' (force->ftm2v = {:.10g}, not "
                    "1): the fluid would have another sound speed and viscosity than the ones "
                    "given. Use a unit style whose force unit is mass*distance/time^2: si, cgs, "
                    "micro, nano or lj",
                    caller, lmp->update->unit_style, ftm2v);
}

std::vector<int> DMP::type_presence(LAMMPS *lmp, int fluid_groupbit)
{
  Atom *atom = lmp->atom;
  const int n = atom->ntypes;
  std::vector<int> mine(n + 1, 0), all(n + 1, 0);
  for (int i = 0; i < atom->nlocal; i++) {
    mine[atom->type[i]] |= 2;
    if (atom->mask[i] & fluid_groupbit) mine[atom->type[i]] |= 1;
  }
  MPI_Allreduce(mine.data(), all.data(), n + 1, MPI_INT, MPI_BOR, lmp->world);
  return all;
}

void DMP::check_exclusions(LAMMPS *lmp, const char *caller, int **computed, const int *takes_part,
                           int fluid_groupbit, const std::vector<int> &presence)
{
  Neighbor *neighbor = lmp->neighbor;
  Atom *atom = lmp->atom;
  Group *group = lmp->group;
  Error *error = lmp->error;
  const char *hint = "exclude only pairs of particles that never move (stationary walls, "
                     "anchors), or remove the exclusion with 'neigh_modify exclude none'";

  auto fluid = [&](int t) {
    return (presence[t] & 1) != 0;
  };
  auto present = [&](int t) {
    return (presence[t] & 2) != 0;
  };
  for (int k = 0; k < neighbor->nex_type; k++) {
    const int a = neighbor->ex1_type[k], b = neighbor->ex2_type[k];
    const int lo = (a < b) ? a : b, hi = (a < b) ? b : a;
    if (!takes_part[a] || !takes_part[b] || !computed[lo][hi]) continue;
    if ((fluid(a) && present(b)) || (fluid(b) && present(a)))
      error->all(FLERR,
                 "{}: 'neigh_modify exclude type {} {}' removes pairs this style computes, and "
                 "type {} holds fluid particles (a moving fix dmp/sph integrates them): they "
                 "would lose those neighbours without a word; {}",
                 caller, a, b, fluid(a) ? a : b, hint);
  }

  const int ng = neighbor->nex_group, nm = neighbor->nex_mol;
  if (ng + nm == 0) return;
  // per group exclusion: fluid atoms and atoms of the style's types in either group;
  // per molecule exclusion: fluid atoms and the number of the style's atoms in its group
  std::vector<int> mine(4 * ng + 2 * nm, 0), all(4 * ng + 2 * nm, 0);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!takes_part[atom->type[i]]) continue;
    const int m = atom->mask[i];
    const int isfluid = (m & fluid_groupbit) ? 1 : 0;
    for (int k = 0; k < ng; k++) {
      if (m & group->bitmask[neighbor->ex1_group[k]]) {
        mine[4 * k] |= isfluid;
        mine[4 * k + 1] = 1;
      }
      if (m & group->bitmask[neighbor->ex2_group[k]]) {
        mine[4 * k + 2] |= isfluid;
        mine[4 * k + 3] = 1;
      }
    }
    for (int k = 0; k < nm; k++)
      if (m & group->bitmask[neighbor->ex_mol_group[k]]) {
        mine[4 * ng + 2 * k] |= isfluid;
        mine[4 * ng + 2 * k + 1] += 1;
      }
  }
  MPI_Allreduce(mine.data(), all.data(), (int) mine.size(), MPI_INT, MPI_SUM, lmp->world);
  for (int k = 0; k < ng; k++) {
    const bool f1 = all[4 * k] > 0, p1 = all[4 * k + 1] > 0;
    const bool f2 = all[4 * k + 2] > 0, p2 = all[4 * k + 3] > 0;
    if ((f1 && p2) || (f2 && p1))
      error->all(FLERR,
                 "{}: 'neigh_modify exclude group {} {}' removes pairs this style computes, and "
                 "group {} holds fluid particles (a moving fix dmp/sph integrates them): they "
                 "would lose those neighbours without a word; {}",
                 caller, group->names[neighbor->ex1_group[k]], group->names[neighbor->ex2_group[k]],
                 group->names[f1 ? neighbor->ex1_group[k] : neighbor->ex2_group[k]], hint);
  }
  for (int k = 0; k < nm; k++)
    if (all[4 * ng + 2 * k] > 0 && all[4 * ng + 2 * k + 1] >= 2)
      error->all(FLERR,
                 "{}: 'neigh_modify exclude molecule/{} {}' removes the pairs this style "
                 "computes between atoms of group {} in {} molecules, and that group holds fluid "
                 "particles (a moving fix dmp/sph integrates them; fluid atoms usually all have "
                 "molecule ID 0): they would lose those neighbours without a word; exclude a "
                 "group without the fluid instead, e.g. 'group bodies subtract all fluid' and "
                 "'neigh_modify exclude molecule/intra bodies'",
                 caller, neighbor->ex_mol_intra[k] ? "intra" : "inter",
                 group->names[neighbor->ex_mol_group[k]], group->names[neighbor->ex_mol_group[k]],
                 neighbor->ex_mol_intra[k] ? "the same" : "different");
}
