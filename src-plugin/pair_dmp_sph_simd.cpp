/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: which compiled copy of the pair loop a rank runs
   (keyword 'simd auto|baseline|avx2|avx512'). The loop is compiled for
   the baseline x86-64 the plugin is built for and twice more, for
   AVX2+FMA and AVX-512, and picked at run time: the plugin stays baseline
   x86-64, so one build runs on any x86-64 node, and still gets the node's
   FMA. The default is 'auto', the fastest copy the CPU runs; 'baseline'
   is the bit-for-bit reference (the faster copies round differently,
   which chaotic runs such as the valve amplify).
------------------------------------------------------------------------- */

#include "pair_dmp_sph_loop.h"

#include "comm.h"
#include "error.h"
#include "utils.h"

#include <cstring>

using namespace LAMMPS_NS;

namespace {
const char *const SIMD_NAMES[] = {"auto", "baseline", "avx2", "avx512"};

bool cpu_has_avx2()
{
#if DMP_SIMD_X86
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

bool cpu_has_avx512()
{
#if DMP_SIMD_X86
  return cpu_has_avx2() && __builtin_cpu_supports("avx512f") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
#else
  return false;
#endif
}
}    // namespace

// the path a 'simd' value names, or -1
int PairDMPSPH::simd_from_name(const char *name)
{
  for (int k = SIMD_AUTO; k <= SIMD_AVX512; k++)
    if (strcmp(name, SIMD_NAMES[k]) == 0) return k;
  return -1;
}

const char *PairDMPSPH::simd_name(int path)
{
  return SIMD_NAMES[path];
}

/* ----------------------------------------------------------------------
   the copy of the pair loop this rank runs, and its table of kernels. A
   forced path the CPU cannot run stops the run (per rank: ranks may sit
   on different nodes); the choice is logged once after each pair_style
   line, as rank 0 made it.
------------------------------------------------------------------------- */

void PairDMPSPH::choose_simd_path()
{
  const bool avx2 = cpu_has_avx2(), avx512 = cpu_has_avx512();
  if (simd_request == SIMD_AUTO)
    simd_path = avx512 ? SIMD_AVX512 : (avx2 ? SIMD_AVX2 : SIMD_BASELINE);
  else
    simd_path = simd_request;
  if (!DMP_SIMD_X86 && simd_path != SIMD_BASELINE)
    error->one(FLERR,
               "pair_style dmp/sph: simd {} is not compiled into this build (it needs GCC or "
               "Clang on x86-64); use 'simd auto' or 'simd baseline'",
               SIMD_NAMES[simd_path]);
  if ((simd_path == SIMD_AVX2 && !avx2) || (simd_path == SIMD_AVX512 && !avx512))
    error->one(FLERR,
               "pair_style dmp/sph: simd {} asks for a CPU with {}, which this one (MPI rank {}) "
               "lacks; use 'simd auto' (the fastest path this CPU runs) or 'simd baseline'",
               SIMD_NAMES[simd_path],
               simd_path == SIMD_AVX2 ? "AVX2 and FMA" : "AVX-512 (F, VL, DQ), AVX2 and FMA",
               comm->me);
  if (!simd_logged && comm->me == 0)
    utils::logmesg(lmp,
                   "pair_style dmp/sph: pair loop compiled for {} (simd {}; CPU has AVX2+FMA: "
                   "{}, AVX-512: {})\n",
                   SIMD_NAMES[simd_path], SIMD_NAMES[simd_request], avx2 ? "yes" : "no",
                   avx512 ? "yes" : "no");
  simd_logged = 1;
  if (simd_path == SIMD_AVX512)
    kernels = DMP::sph_kernels_avx512();
  else if (simd_path == SIMD_AVX2)
    kernels = DMP::sph_kernels_avx2();
  else
    kernels = DMP::sph_kernels_baseline();
}
