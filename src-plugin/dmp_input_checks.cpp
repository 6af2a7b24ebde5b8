/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   Input checks the styles share (dmp_input_checks.h).
------------------------------------------------------------------------- */

#include "dmp_input_checks.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "lammps.h"
#include "neighbor.h"
#include "update.h"

using namespace LAMMPS_NS;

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
