/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The per-atom record pair_style dmp/sph packs once per step for its
   pair loop (owned + ghost atoms; pair_dmp_sph_pack.cpp writes it, the
   loops of pair_dmp_sph_loop.h and pair_dmp_sph_avx.cpp read it): DIM
   positions, DIM velocity estimates, then p/rho^2, m/rho and m, and with
   mirror walls DIM velocities for the viscous term (the mirrored one for
   wall particles). The inner loop so reads one record per neighbour
   instead of six scattered arrays.
------------------------------------------------------------------------- */

#ifndef DMP_SPH_RECORDS_H
#define DMP_SPH_RECORDS_H

#include <limits>

namespace LAMMPS_NS {
namespace DMP {

  template <int DIM, int MIRROR> struct SPHRecord {
    static constexpr int X = 0;
    static constexpr int U = DIM;
    static constexpr int P = 2 * DIM;
    static constexpr int MR = 2 * DIM + 1;
    static constexpr int M = 2 * DIM + 2;
    static constexpr int UV = MIRROR ? 2 * DIM + 3 : DIM;
    static constexpr int STRIDE = 2 * DIM + 3 + (MIRROR ? DIM : 0);
  };
  // the longest record, which the packed array is sized for
  constexpr int SPH_RECORD_MAX = SPHRecord<3, 1>::STRIDE;

  // valid densities are positive and finite; written with comparisons only, so that the
  // packing loop folds it into a flag without a branch (NaN fails both)
  inline bool density_ok(double r)
  {
    return (r > 0.0) & (r <= std::numeric_limits<double>::max());
  }

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
