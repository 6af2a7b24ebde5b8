/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/sph: velocity-Verlet integration of SPH particles, their
   density and velocity estimate; "stationary" integrates density only
   (fixed wall particles). Doc: doc/fix_dmp_sph.md
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(dmp/sph,FixDMPSPH);
// clang-format on
#else

#ifndef DMP_FIX_DMP_SPH_H
#define DMP_FIX_DMP_SPH_H

#include "dmp_sph_state.h"
#include "fix.h"

namespace LAMMPS_NS {

class FixDMPSPH : public Fix {
 public:
  FixDMPSPH(class LAMMPS *, int, char **);
  ~FixDMPSPH() override;

  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void reset_dt() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  double memory_usage() override;

  bool is_stationary() const { return stationary; }

 protected:
  int stationary;     // 1: density only, x and v stay
  int vest_mode;      // VEST_INIT or VEST_KEEP
  int vest_ready;     // vest holds a valid estimate (set once, kept by restarts)
  int density;        // DENSITY_PREDICT or DENSITY_HALFSTEP
  double *drho_old;   // drho at the start of the step, from initial to final integrate
  double dtv, dtf;
  DMP::SPHStateIndex state;
};

}    // namespace LAMMPS_NS

#endif
#endif
