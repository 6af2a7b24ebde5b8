/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/lsm: velocity-Verlet integration of Lattice Spring Model bodies
   whose springs (the bond style's forces) take N sub-steps per time step,
   under run_style verlet. Doc: doc/fix_dmp_lsm.md
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(dmp/lsm,FixDMPLSM);
// clang-format on
#else

#ifndef DMP_FIX_DMP_LSM_H
#define DMP_FIX_DMP_LSM_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixDMPLSM : public Fix {
 public:
  FixDMPLSM(class LAMMPS *, int, char **);
  ~FixDMPLSM() override;

  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void pre_force(int) override;
  void post_force(int) override;
  void final_integrate() override;
  void reset_dt() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 protected:
  int nsub;            // the springs' sub-steps per time step (1: plain velocity Verlet)
  double dtv;          // the outer step dt
  double dtf;          // dt/2 in force-to-velocity units: the outer half kick
  double dts, dtfs;    // the sub-step h = dt/N and h/2 in force-to-velocity units
  int send_v;          // 1: the sub-steps send the ghosts' velocities too (a dashpot bond)
  double **fbond;      // the bond forces alone at the current positions (local + ghost rows)
  int nmax_fbond;      // rows allocated in fbond
  // the group's owned atoms, listed again at each rebuild of the neighbour lists (the only
  // time atoms are reordered), before the force pass: the sub-steps visit the bodies, not
  // every atom
  std::vector<int> mine;
  std::vector<int> rows;    // fbond's owned rows that clear_fbond() zeroes (list_group())
  // the bond style whose force pass fills fbond this step (pre_force to post_force), or
  // nullptr: then post_force evaluates the bonds itself
  class BondDMPSpring *tapped;

  void list_group();
  void clear_fbond();
  void bond_forces();
  void release_tap();
  void kick_drift(double slow_kick, double bond_kick, int drift);
  void check_integrators();
};

}    // namespace LAMMPS_NS

#endif
#endif
