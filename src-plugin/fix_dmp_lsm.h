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
  // the group's owned atoms, listed after each force pass (atoms are reordered only when
  // neighbour lists are rebuilt, before it): the sub-steps visit the bodies, not every atom
  std::vector<int> mine;

  void list_group();
  void bond_forces();
  void kick_drift(double slow_kick, double bond_kick, int drift);
  void check_integrators();
};

}    // namespace LAMMPS_NS

#endif
#endif
