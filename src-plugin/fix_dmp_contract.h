/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/contract: the pulsed muscle contraction of Baksamawi et al.
   2021 (section 2.2): a force toward the channel axis on flexible wall
   section 1, then on section 2, alternating. Doc: doc/fix_dmp_contract.md
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(dmp/contract,FixDMPContract);
// clang-format on
#else

#ifndef DMP_FIX_DMP_CONTRACT_H
#define DMP_FIX_DMP_CONTRACT_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixDMPContract : public Fix {
 public:
  FixDMPContract(class LAMMPS *, int, char **);

  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void post_force_respa(int, int, int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  // force on one atom of section s (0 or 1) at simulation time t
  double section_force(int s, double t) const;

 protected:
  double fmag;       // F: force per atom, or per section with 'distribute total'
  double axis;       // the channel axis, y = axis
  double period;     // one cycle: section 1 for the first half, section 2 for the second
  double tstart;     // contraction begins at this simulation time
  int waveform;      // SQUARE or SMOOTH
  int distribute;    // PERATOM or TOTAL
  int sec_group[2], sec_bit[2];
  bigint sec_count[2];
  double applied[2];       // force per atom applied this step, for thermo output
  double time_offset;      // restarted runs: saved time - LAMMPS's time at the restart
  double restored_time;    // time from a restart file, until the first setup uses it
  int ilevel_respa;        // run_style respa: the level the force is added at (outermost)
  std::vector<std::string> restart_ids;    // dmp/contract entries of a restart file read before us
  double current_time() const;
};

}    // namespace LAMMPS_NS

#endif
#endif
