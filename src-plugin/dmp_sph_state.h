/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   Where the per-atom SPH state lives.

   A plugin cannot add an atom style, so the SPH state is held in custom
   per-atom properties created by fix property/atom:

     fix dmp_sph_state all property/atom d_rho d_drho d2_vest 3

   rho (density), drho (its rate) and vest (the velocity estimate used by
   the viscous term). Being ordinary custom properties, they are read from
   data files (read_data ... fix dmp_sph_state NULL dmp_sph_state), set with
   "set ... d_rho", dumped as d_rho / d2_vest[1], and stored by write_data
   and restart files, so a restarted run continues bit for bit.
------------------------------------------------------------------------- */

#ifndef DMP_SPH_STATE_H
#define DMP_SPH_STATE_H

#include "atom.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {
class Fix;
namespace DMP {

  // Indices into Atom::dvector / Atom::darray, looked up once per run;
  // the arrays themselves move when atoms grow, so callers take the
  // pointers fresh on every use.
  struct SPHStateIndex {
    int rho = -1;
    int drho = -1;
    int vest = -1;
  };

  // Finds rho, drho and vest or stops with an error that names the calling
  // command and the fix property/atom line that defines them.
  SPHStateIndex find_sph_state(LAMMPS *lmp, const char *caller);

  // stops with a named error unless every type has a mass (or atoms carry rmass)
  void check_masses(LAMMPS *lmp, const char *caller);

  // the atoms, over all ranks, whose mask holds every bit of 'bits' (e.g. the atoms in
  // two groups at once, for the double-integration checks)
  bigint count_in_all_groups(LAMMPS *lmp, int bits);

  // OR of the group bits of every fix dmp/sph that moves its atoms (its
  // time_integrate flag, 0 for 'stationary'): those atoms carry a velocity
  // estimate; all others enter with their velocity v. nfix, if given,
  // receives the number of fix dmp/sph of any mode.
  int moving_sph_groupbit(LAMMPS *lmp, int *nfix = nullptr);

  // vest = v for the owned atoms outside groupbit (walls, LSM particles,
  // atoms under fix move), so one vest array serves every pair style
  void vest_from_v(Atom *atom, const SPHStateIndex &s, int groupbit);

  // forward communication of rho and vest (4 values per atom) for the
  // pair styles that read them from ghost atoms
  int pack_rho_vest(Atom *atom, const SPHStateIndex &s, int n, const int *list, double *buf);
  void unpack_rho_vest(Atom *atom, const SPHStateIndex &s, int n, int first, const double *buf);
  static constexpr int RHO_VEST_SIZE = 4;

  // stops, before a run, when the restart file just read holds per-atom
  // values of a fix property/atom that no fix of that ID took back while
  // another fix property/atom (the SPH state under a new ID) started from
  // zero: the restart's densities and velocity estimates would be lost
  void check_restart_state(LAMMPS *lmp, const char *caller);

  // IDs of the restart file's global fix entries of this style (empty when
  // no restart file was read, or its lists were already consumed by a run)
  std::vector<std::string> restart_global_ids(LAMMPS *lmp, const char *style);

  // at init: stops when one of those IDs is not defined again with the same
  // style, so the state the restart file holds for it (the fix's clock,
  // its velocity-estimate flag) would be dropped without a word; then
  // clears ids, so the check runs at the first init only
  void check_restart_ids(LAMMPS *lmp, Fix *self, std::vector<std::string> &ids, const char *what);

  // stops under a unit style whose force unit is not mass*distance/time^2
  // (force->ftm2v != 1: real, metal, electron): the SPH forces are computed
  // without conversion, so there they would be a fluid of another c0 and mu
  void check_force_units(LAMMPS *lmp, const char *caller);

  // per type t: bit 1 set if type t has atoms in fluid_groupbit, bit 2 if it
  // has atoms at all (summed over all ranks)
  std::vector<int> type_presence(LAMMPS *lmp, int fluid_groupbit);

  // stops when a neigh_modify exclude (type, group or molecule) removes
  // pairs of this style's type pairs (computed[i][j], i <= j, types with
  // takes_part[t]) that involve fluid particles (atoms in fluid_groupbit)
  void check_exclusions(LAMMPS *lmp, const char *caller, int **computed, const int *takes_part,
                        int fluid_groupbit, const std::vector<int> &presence);

  inline double *state_rho(Atom *atom, const SPHStateIndex &s)
  {
    return atom->dvector[s.rho];
  }
  inline double *state_drho(Atom *atom, const SPHStateIndex &s)
  {
    return atom->dvector[s.drho];
  }
  inline double **state_vest(Atom *atom, const SPHStateIndex &s)
  {
    return atom->darray[s.vest];
  }
}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
