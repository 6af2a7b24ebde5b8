/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/lj42: the 4-2 Lennard-Jones attraction between "sticky"
   particles, U = 4 eps [(r* / r)^4 - (r* / r)^2] for r < rc (Baksamawi et al.
   2021, eq. (11)). Doc: doc/pair_dmp_lj42.md
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(dmp/lj42,PairDMPLJ42);
// clang-format on
#else

#ifndef DMP_PAIR_DMP_LJ42_H
#define DMP_PAIR_DMP_LJ42_H

#include "pair.h"

namespace LAMMPS_NS {

class PairDMPLJ42 : public Pair {
 public:
  PairDMPLJ42(class LAMMPS *);
  ~PairDMPLJ42() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;

 protected:
  double cut_global;       // in units of r* when rc_in_rstar, else absolute
  int rc_in_rstar;         // 1: cutoffs given as multiples of r* (default 3)
  int cut_global_given;    // 1: the pair_style line gave rc (or a restart file did)
  double **cut, **epsilon, **rstar;
  double **lj1, **lj2;    // 16 eps r*^4 and 8 eps r*^2: F/r = lj1/r^6 - lj2/r^4
  double **lj3, **lj4;    // 4 eps r*^4 and 4 eps r*^2: U = lj3/r^4 - lj4/r^2
  double **offset;

  void allocate();
  template <int EVFLAG, int EFLAG, int NEWTON> void eval();
};

}    // namespace LAMMPS_NS

#endif
#endif
