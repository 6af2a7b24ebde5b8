/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   Input checks the styles share: masses, the unit style, atoms in two
   groups at once, which types hold fluid, and neigh_modify exclusions
   that would remove pairs from the fluid. Each stops with an error that
   names the calling command, the bad value and the fix.
------------------------------------------------------------------------- */

#ifndef DMP_INPUT_CHECKS_H
#define DMP_INPUT_CHECKS_H

#include "lmptype.h"

#include <vector>

namespace LAMMPS_NS {
class LAMMPS;
namespace DMP {

  // stops with a named error unless every type has a mass (or atoms carry rmass)
  void check_masses(LAMMPS *lmp, const char *caller);

  // the atoms, over all ranks, whose mask holds every bit of 'bits' (e.g. the atoms in
  // two groups at once, for the double-integration checks)
  bigint count_in_all_groups(LAMMPS *lmp, int bits);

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

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
