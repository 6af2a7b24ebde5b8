/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   Where the per-atom SPH state lives.

   A plugin cannot add an atom style, so the SPH state is held in custom
   per-atom properties created by fix property/atom:

     fix dmp_sph_state all property/atom d_rho d_drho d2_vest 3

   rho (density), drho (its rate) and vest (the velocity estimate used by
   the viscous term). Being ordinary custom properties, they are read from
   data files (read_data ... fix dmp_sph_state NULL "SPH State"), set with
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

  inline double *state_rho(Atom *atom, const SPHStateIndex &s) { return atom->dvector[s.rho]; }
  inline double *state_drho(Atom *atom, const SPHStateIndex &s) { return atom->dvector[s.drho]; }
  inline double **state_vest(Atom *atom, const SPHStateIndex &s) { return atom->darray[s.vest]; }
}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
