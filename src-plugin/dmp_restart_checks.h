/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   Checks of what a restart file holds for the fixes of this plugin: the
   SPH state (a fix property/atom) and the global state of fixes such as
   dmp/sph and dmp/contract must come back under their IDs, or they would
   be lost without a word.
------------------------------------------------------------------------- */

#ifndef DMP_RESTART_CHECKS_H
#define DMP_RESTART_CHECKS_H

#include <string>
#include <vector>

namespace LAMMPS_NS {
class Fix;
class LAMMPS;
namespace DMP {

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

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
