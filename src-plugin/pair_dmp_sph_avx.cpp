/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: the copies of the pair loop for AVX2+FMA and
   AVX-512 ('simd avx2|avx512', or 'simd auto' on a CPU that has them).
   Each is eval_body compiled for its target, and in 2D with one h and mu
   (the valve's scenes) on ordinary steps the four-pair loop below. They
   round differently from the baseline copy (fused multiply-adds), which
   is why a deck opts in to them. x86-64 with GCC or Clang only; elsewhere
   their tables are nullptr, and pair_dmp_sph_simd.cpp refuses the paths.
------------------------------------------------------------------------- */

#include "pair_dmp_sph_loop.h"

using namespace LAMMPS_NS;

#if DMP_SIMD_X86
#include <immintrin.h>

template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
DMP_TARGET_AVX2 void PairDMPSPH::eval_avx2()
{
  if (DIM == 2 && UNIFORM && !EVFLAG) return eval_pairs4<NEWTON, MIRROR, CORE>();
  eval_body<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();
}

template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
DMP_TARGET_AVX512 void PairDMPSPH::eval_avx512()
{
  if (DIM == 2 && UNIFORM && !EVFLAG) return eval_pairs4<NEWTON, MIRROR, CORE>();
  eval_body<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();
}

/* ----------------------------------------------------------------------
   eval_body's loop for the AVX2 and AVX-512 copies in 2D with one h and
   mu (the valve's and the channel's scenes) on ordinary steps: four
   neighbours j of atom i per pass, one in each lane of a 256-bit
   register. Why: the scalar loop is bound by its instruction count (about
   45 per pair, 17 of them multiplies on the core's two multiply ports),
   not by memory (its time per pair is the same with 2k and 90k atoms);
   here one instruction does a term for four pairs, so the arithmetic
   shrinks to about a quarter, and what is left is the transposition of
   four records into lanes and the scatter to j. The pair's arithmetic is
   eval_body's, term for term and in its order (the compiler contracts
   multiply-adds in both); what is summed into i and scattered to j is then
   added one pair at a time in the list's order, as eval_body does. Lanes
   past the list's end read the first neighbour again, and lanes beyond h
   are computed and masked to exact zeros, which the scatter adds (no
   branch per lane: in a moving fluid, which pairs of the pruned list lie
   beyond h changes from step to step, and such a branch is mispredicted
   often; the sums are unchanged, bit for bit). Four lanes and not eight: an atom has about
   ten neighbours within h, which fill three passes of four.
------------------------------------------------------------------------- */

// the 128-bit rows a, b, c, d of four records as lanes 0-3 of their two fields
DMP_TARGET_AVX2 inline void lanes_of(const double *a, const double *b, const double *c,
                                     const double *d, __m256d &lo, __m256d &hi)
{
  const __m256d ac =
      _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(a)), _mm_loadu_pd(c), 1);
  const __m256d bd =
      _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(b)), _mm_loadu_pd(d), 1);
  lo = _mm256_unpacklo_pd(ac, bd);
  hi = _mm256_unpackhi_pd(ac, bd);
}

template <int NEWTON, int MIRROR, int CORE> DMP_TARGET_AVX2 inline void PairDMPSPH::eval_pairs4()
{
  using L = DMP::SPHRecord<2, MIRROR>;
  const LoopData ld = loop_data();
  double **f = ld.f;
  double *drho = ld.drho;
  const int nlocal = ld.nlocal;
  const double *const pk = ld.packed;

  const __m256d h = _mm256_set1_pd(uni_h);
  const __m256d cutsq = _mm256_set1_pd(uni_h * uni_h);
  const __m256d gf = _mm256_set1_pd(uni_gf);
  const double mu2 = 2.0 * uni_mu;
  const __m256d rc = _mm256_set1_pd(uni_core_rc);
  const __m256d rmin = _mm256_set1_pd(DMP::SPH_CORE_RMIN * uni_core_rc);
  const __m256d w2 = _mm256_set1_pd(uni_core_w2);
  // first[n]: the first n lanes set (a pass that reaches the end of the list holds n < 4)
  const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d zero = _mm256_setzero_pd();
  const __m256d first[5] = {zero, _mm256_blend_pd(zero, ones, 0x1),
                            _mm256_blend_pd(zero, ones, 0x3), _mm256_blend_pd(zero, ones, 0x7),
                            ones};

  for (int ii = 0; ii < ld.inum; ii++) {
    const int i = ld.ilist[ii];
    const double *pi = pk + (bigint) i * L::STRIDE;
    const __m256d xi = _mm256_set1_pd(pi[L::X]), yi = _mm256_set1_pd(pi[L::X + 1]);
    const __m256d uxi = _mm256_set1_pd(pi[L::U]), uyi = _mm256_set1_pd(pi[L::U + 1]);
    const __m256d vxi = _mm256_set1_pd(pi[L::UV]), vyi = _mm256_set1_pd(pi[L::UV + 1]);
    const __m256d press_i = _mm256_set1_pd(pi[L::P]);
    const double m_i = pi[L::M];
    const __m256d mi = _mm256_set1_pd(m_i);
    const __m256d mneg_i = _mm256_set1_pd(-m_i);
    const __m256d visc_i = _mm256_set1_pd(mu2 * pi[L::MR]);
    __m128d fi = _mm_setzero_pd();
    double drho_i = 0.0;

    const int *jlist = ld.firstneigh[i];
    const int jnum = ld.numneigh[i];
    for (int jj = 0; jj < jnum; jj += 4) {
      const int n = std::min(4, jnum - jj);
      int j[4];
      j[0] = jlist[jj] & NEIGHMASK;
      for (int k = 1; k < 4; k++) j[k] = (k < n) ? (jlist[jj + k] & NEIGHMASK) : j[0];
      const double *p[4];
      for (int k = 0; k < 4; k++) p[k] = pk + (bigint) j[k] * L::STRIDE;

      __m256d xj, yj;
      lanes_of(p[0] + L::X, p[1] + L::X, p[2] + L::X, p[3] + L::X, xj, yj);
      const __m256d dx = _mm256_sub_pd(xi, xj);
      const __m256d dy = _mm256_sub_pd(yi, yj);
      const __m256d rsq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
      const __m256d live = _mm256_and_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ), first[n]);
      const int lanes = _mm256_movemask_pd(live);
      if (!lanes) continue;

      const __m256d r = _mm256_sqrt_pd(rsq);
      const __m256d dh = _mm256_sub_pd(h, r);
      const __m256d wfd = _mm256_mul_pd(_mm256_mul_pd(gf, dh), dh);

      __m256d uxj, uyj;
      lanes_of(p[0] + L::U, p[1] + L::U, p[2] + L::U, p[3] + L::U, uxj, uyj);
      const __m256d dvx = _mm256_sub_pd(uxi, uxj);
      const __m256d dvy = _mm256_sub_pd(uyi, uyj);
      __m256d dvvx = dvx, dvvy = dvy;
      if (MIRROR) {
        __m256d wxj, wyj;
        lanes_of(p[0] + L::UV, p[1] + L::UV, p[2] + L::UV, p[3] + L::UV, wxj, wyj);
        dvvx = _mm256_sub_pd(vxi, wxj);
        dvvy = _mm256_sub_pd(vyi, wyj);
      }
      const __m256d vdotr = _mm256_add_pd(_mm256_mul_pd(dvx, dx), _mm256_mul_pd(dvy, dy));
      __m256d pj, mrj;
      lanes_of(p[0] + L::P, p[1] + L::P, p[2] + L::P, p[3] + L::P, pj, mrj);
      const __m256d mj = _mm256_set_pd(p[3][L::M], p[2][L::M], p[1][L::M], p[0][L::M]);
      __m256d fpress =
          _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(mneg_i, mj), _mm256_add_pd(press_i, pj)), wfd);
      if (CORE) {
        const __m256d in_core = _mm256_cmp_pd(r, rc, _CMP_LT_OQ);
        if (_mm256_movemask_pd(in_core) & lanes) {
          const __m256d k =
              _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(w2, mi), mj), _mm256_add_pd(mi, mj));
          const __m256d push =
              _mm256_div_pd(_mm256_mul_pd(k, _mm256_sub_pd(rc, r)), _mm256_max_pd(r, rmin));
          fpress = _mm256_add_pd(fpress, _mm256_and_pd(in_core, push));
        }
      }
      const __m256d fvisc = _mm256_mul_pd(_mm256_mul_pd(visc_i, mrj), wfd);
      // lanes beyond h or past the list's end give exact zeros, which change no sum
      const __m256d fx =
          _mm256_and_pd(live, _mm256_add_pd(_mm256_mul_pd(dx, fpress), _mm256_mul_pd(dvvx, fvisc)));
      const __m256d fy =
          _mm256_and_pd(live, _mm256_add_pd(_mm256_mul_pd(dy, fpress), _mm256_mul_pd(dvvy, fvisc)));
      const __m256d vw = _mm256_and_pd(live, _mm256_mul_pd(vdotr, wfd));
      alignas(32) double dr_i[4], dr_j[4];
      _mm256_store_pd(dr_i, _mm256_mul_pd(mj, vw));
      _mm256_store_pd(dr_j, _mm256_mul_pd(mi, vw));
      // lanes 0 and 2 in f02, 1 and 3 in f13, each as (fx, fy)
      const __m256d f02 = _mm256_unpacklo_pd(fx, fy), f13 = _mm256_unpackhi_pd(fx, fy);
      const __m128d fij[4] = {_mm256_castpd256_pd128(f02), _mm256_castpd256_pd128(f13),
                              _mm256_extractf128_pd(f02, 1), _mm256_extractf128_pd(f13, 1)};

      // one pair at a time, in the list's order
      for (int k = 0; k < 4; k++) {
        fi = _mm_add_pd(fi, fij[k]);
        drho_i += dr_i[k];
        if (NEWTON || j[k] < nlocal) {
          _mm_storeu_pd(f[j[k]], _mm_sub_pd(_mm_loadu_pd(f[j[k]]), fij[k]));
          drho[j[k]] += dr_j[k];
        }
      }
    }
    _mm_storeu_pd(f[i], _mm_add_pd(_mm_loadu_pd(f[i]), fi));
    drho[i] += drho_i;
  }
}

namespace LAMMPS_NS {
namespace DMP {
  template <> struct SPHLoopCopy<PairDMPSPH::SIMD_AVX2> {
    template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
    static PairDMPSPH::Kernel kernel()
    {
      return &PairDMPSPH::eval_avx2<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>;
    }
  };
  template <> struct SPHLoopCopy<PairDMPSPH::SIMD_AVX512> {
    template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
    static PairDMPSPH::Kernel kernel()
    {
      return &PairDMPSPH::eval_avx512<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>;
    }
  };
}    // namespace DMP
}    // namespace LAMMPS_NS

const PairDMPSPH::Kernel *DMP::sph_kernels_avx2()
{
  return sph_kernel_table<SPHLoopCopy<PairDMPSPH::SIMD_AVX2>>();
}

const PairDMPSPH::Kernel *DMP::sph_kernels_avx512()
{
  return sph_kernel_table<SPHLoopCopy<PairDMPSPH::SIMD_AVX512>>();
}

#else

const PairDMPSPH::Kernel *DMP::sph_kernels_avx2()
{
  return nullptr;
}

const PairDMPSPH::Kernel *DMP::sph_kernels_avx512()
{
  return nullptr;
}

#endif
