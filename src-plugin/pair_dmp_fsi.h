/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/fsi: fluid-structure coupling between SPH particles and
   Lattice Spring Model (or wall) particles (Baksamawi et al. 2021,
   section 2.1.3): a repulsive 12-6 force for no penetration plus an
   SPH-like viscous force for no slip. Doc: doc/pair_dmp_fsi.md
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(dmp/fsi,PairDMPFSI);
// clang-format on
#else

#ifndef DMP_PAIR_DMP_FSI_H
#define DMP_PAIR_DMP_FSI_H

#include "dmp_wall_mirror.h"

#include <vector>

namespace LAMMPS_NS {

class PairDMPFSI : public DMP::NoSlipPair {
 public:
  PairDMPFSI(class LAMMPS *);
  ~PairDMPFSI() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void setup() override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;

 protected:
  double **kwall, **rstar, **mu, **hvisc;    // coefficients as given
  double **rcrep_sq;                         // (2^(1/6) r*)^2: end of the repulsion
  double **gradfac;                          // Lucy (1/r) dW/dr = gradfac (h - r)^2
  double **cut;
  double **rstar_sq, **coincide_sq;    // r*^2, and (1e-3 r*)^2: closer is an overlap
  double **visc_sq;                    // h^2 where mu > 0, else 0: the viscous term's reach
  double **twomu;                      // 2 mu
  int *takes_part;                     // types that appear in a dmp/fsi pair_coeff
  int **computed;    // init_one(i, j) was called this init: the pair is ours (input checks)
  std::vector<int> inside;    // within_cutoff(): positions in jlist of the interacting pairs

  void allocate();
  double repulsion(int itype, int jtype, double rsq, double &energy) const;
  template <int DIM, int EVFLAG> void eval(double **uvel, bool newton);
  template <int DIM> int within_cutoff(int i, const int *jlist, int jnum);
  void overlap_error(int i, int j, double rsq);
  void density_error(int i, int j);
};

}    // namespace LAMMPS_NS

#endif
#endif
