/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: the copy of the pair loop for the baseline x86-64
   the plugin is built for (or any other CPU), the default ('simd
   baseline'): bit for bit the results of the builds before the faster
   copies existed, and the same on every machine.
------------------------------------------------------------------------- */

#include "pair_dmp_sph_loop.h"

using namespace LAMMPS_NS;

template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
void PairDMPSPH::eval_baseline()
{
  eval_body<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();    // inlined here
}

namespace LAMMPS_NS {
namespace DMP {
  template <> struct SPHLoopCopy<PairDMPSPH::SIMD_BASELINE> {
    template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
    static PairDMPSPH::Kernel kernel()
    {
      return &PairDMPSPH::eval_baseline<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>;
    }
  };
}    // namespace DMP
}    // namespace LAMMPS_NS

const PairDMPSPH::Kernel *DMP::sph_kernels_baseline()
{
  return sph_kernel_table<SPHLoopCopy<PairDMPSPH::SIMD_BASELINE>>();
}
