/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The per-type-pair coefficients in a restart file, as dmp/sph, dmp/fsi
   and dmp/lj42 write them (after their settings): for each type pair
   i <= j its setflag (an int), and for a set pair one double from each
   coefficient array, in the order given. Rank 0 reads, all ranks get it.
------------------------------------------------------------------------- */

#ifndef DMP_PAIR_RESTART_H
#define DMP_PAIR_RESTART_H

#include "comm.h"
#include "lammps.h"
#include "utils.h"

#include <cstdio>
#include <initializer_list>
#include <mpi.h>
#include <vector>

namespace LAMMPS_NS {
namespace DMP {

  inline void write_pair_coeffs(FILE *fp, int ntypes, int **setflag,
                                std::initializer_list<double **> coeffs)
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++) {
        fwrite(&setflag[i][j], sizeof(int), 1, fp);
        if (!setflag[i][j]) continue;
        for (double **c : coeffs) fwrite(&c[i][j], sizeof(double), 1, fp);
      }
  }

  // setflag and the arrays must be allocated for ntypes already
  inline void read_pair_coeffs(LAMMPS *lmp, FILE *fp, int ntypes, int **setflag,
                               std::initializer_list<double **> coeffs)
  {
    const int me = lmp->comm->me;
    const int nc = (int) coeffs.size();
    std::vector<double> v(nc);
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++) {
        if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, lmp->error);
        MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, lmp->world);
        if (!setflag[i][j]) continue;
        if (me == 0) utils::sfread(FLERR, v.data(), sizeof(double), nc, fp, nullptr, lmp->error);
        MPI_Bcast(v.data(), nc, MPI_DOUBLE, 0, lmp->world);
        int k = 0;
        for (double **c : coeffs) c[i][j] = v[k++];
      }
  }

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
