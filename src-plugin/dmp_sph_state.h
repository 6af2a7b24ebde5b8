/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   Where the per-atom SPH state lives, which atoms carry a velocity
   estimate, and the state's forward communication. The checks the styles
   share are in dmp_input_checks.h, those of restart files in
   dmp_restart_checks.h.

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

namespace LAMMPS_NS {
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
