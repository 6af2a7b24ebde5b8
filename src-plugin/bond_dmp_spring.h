/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   bond_style dmp/spring: the harmonic spring of bond_style harmonic,
   E = K (r - r0)^2, with a dashpot along the bond on the relative velocity
   of the two bonded atoms (a Kelvin-Voigt element). Doc: doc/bond_dmp_spring.md
------------------------------------------------------------------------- */

#ifdef BOND_CLASS
// clang-format off
BondStyle(dmp/spring,BondDMPSpring);
// clang-format on
#else

#ifndef DMP_BOND_DMP_SPRING_H
#define DMP_BOND_DMP_SPRING_H

#include "bond.h"

namespace LAMMPS_NS {

class BondDMPSpring : public Bond {
 public:
  BondDMPSpring(class LAMMPS *);
  ~BondDMPSpring() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;

  // whether some bond type has a dashpot (gamma > 0), so that the forces read velocities
  bool damped() const;
  // whether the bond style in use (dmp/spring itself, or as a sub-style of bond_style
  // hybrid) reads the velocities of the bonded atoms: then whoever moves atoms between
  // LAMMPS's own communications (fix dmp/lsm's sub-steps) must send the ghosts' velocities
  static bool reads_velocities(Bond *bond);

  // a second force array that, while set, receives every bond force compute() adds to
  // atom->f, with the same operations: fix dmp/lsm takes the springs' forces alone from
  // Verlet's force pass this way instead of evaluating them a second time at the same x
  void set_tap(double **extra) { tap = extra; }
  double **tapped() const { return tap; }

 protected:
  double *k;        // E = k (r - r0)^2, as bond_style harmonic's K
  double *r0;       // rest length
  double *gamma;    // dashpot coefficient (force per relative velocity along the bond)
  double **tap;     // set_tap(): nullptr, or where the bond forces go as well

  void allocate();
  double parse_coeff(const char *value, const char *what, const char *name, const char *rule,
                     const char *type) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
