/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The pair loop of pair_style dmp/sph and its kernel tables, for the
   files that compile its copies (pair_dmp_sph_loop.cpp: baseline x86-64;
   pair_dmp_sph_avx.cpp: AVX2+FMA and AVX-512) and for compute's dispatch.

   - dimension, newton, "all pairs share h and mu", the mirror walls, the
     energy/virial tally and the core are template parameters, so the 2D
     loop carries no z, the uniform one no per-pair table lookups, and the
     loop of ordinary steps no tally;
   - every combination is compiled once per instruction set, and compute
     calls the one its step needs through a table of 64 pointers per
     instruction set, indexed by sph_kernel_key() (one bit per parameter);
   - eval_body is forced inline into the wrapper of each instruction set,
     so each copy is compiled for its own target while the rest of the
     plugin stays baseline x86-64 (GCC and Clang: the target attribute and
     __builtin_cpu_supports; elsewhere only the baseline copy).
------------------------------------------------------------------------- */

#ifndef DMP_PAIR_DMP_SPH_LOOP_H
#define DMP_PAIR_DMP_SPH_LOOP_H

#include "pair_dmp_sph.h"

#include "dmp_sph_records.h"

#include "atom.h"
#include "neigh_list.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DMP_SIMD_X86 1
#define DMP_ALWAYS_INLINE inline __attribute__((always_inline))
#define DMP_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define DMP_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma")))
#else
#define DMP_SIMD_X86 0
#define DMP_ALWAYS_INLINE inline
#endif

namespace LAMMPS_NS {
namespace DMP {

  // the core's force k (rc - r) del/r is taken with r at least this fraction of rc, so that
  // two particles on top of each other get a finite push instead of 0/0
  constexpr double SPH_CORE_RMIN = 1e-6;

  // a kernel's place in a table: bit 5 the dimension (0: 2D, 1: 3D), then newton, uniform,
  // mirror, evflag and core
  constexpr int SPH_NKERNELS = 64;
  inline int sph_kernel_key(int dim, bool newton, bool uniform, bool mirror, bool evflag, bool core)
  {
    return (dim == 3) << 5 | newton << 4 | uniform << 3 | mirror << 2 | evflag << 1 | (int) core;
  }

  // bit b of a kernel's place k
  constexpr int sph_kernel_bit(int k, int b)
  {
    return (k >> b) & 1;
  }

  // table[0..K] from Copy::kernel<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>(), with the
  // parameters of each index as sph_kernel_key sets its bits
  template <class Copy, int K> struct SPHKernelFill {
    static void into(PairDMPSPH::Kernel *table)
    {
      table[K] = Copy::template kernel<2 + sph_kernel_bit(K, 5), sph_kernel_bit(K, 4),
                                       sph_kernel_bit(K, 3), sph_kernel_bit(K, 2),
                                       sph_kernel_bit(K, 1), sph_kernel_bit(K, 0)>();
      SPHKernelFill<Copy, K - 1>::into(table);
    }
  };
  template <class Copy> struct SPHKernelFill<Copy, -1> {
    static void into(PairDMPSPH::Kernel *) {}
  };

  // the table of one copy (SPHLoopCopy<ISA>), made once
  template <class Copy> const PairDMPSPH::Kernel *sph_kernel_table()
  {
    struct Table {
      PairDMPSPH::Kernel kernel[SPH_NKERNELS];
      Table() { SPHKernelFill<Copy, SPH_NKERNELS - 1>::into(kernel); }
    };
    static const Table table;
    return table.kernel;
  }

  // the tables, each defined in the file of its instruction set (nullptr where not compiled)
  const PairDMPSPH::Kernel *sph_kernels_baseline();
  const PairDMPSPH::Kernel *sph_kernels_avx2();
  const PairDMPSPH::Kernel *sph_kernels_avx512();

}    // namespace DMP

// what the pair loops read of the atoms and the list, taken into locals once per call (the
// stores into f and drho could alias the members, which would be reloaded for every
// neighbour); the list is the pruned one where there is one (the same pairs within h, in the
// same order), else LAMMPS's
inline PairDMPSPH::LoopData PairDMPSPH::loop_data() const
{
  const bool pruned = prune.margin() > 0.0;
  return {atom->f,
          DMP::state_drho(atom, state),
          atom->nlocal,
          packed,
          list->inum,
          list->ilist,
          pruned ? prune.numneigh : list->numneigh,
          pruned ? prune.firstneigh : list->firstneigh};
}

// EVFLAG is a template parameter so that the loop of ordinary steps holds no
// call to ev_tally_xyz, across which the per-i values would be spilled; CORE so
// that a loop without the core holds none of its work
template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
DMP_ALWAYS_INLINE void PairDMPSPH::eval_body()
{
  using L = DMP::SPHRecord<DIM, MIRROR>;
  const LoopData ld = loop_data();
  double **f = ld.f;
  double *drho = ld.drho;
  const int *type = atom->type;
  const int nlocal = ld.nlocal;
  const double *const pk = ld.packed;

  // the uniform case reads h, mu and the kernel factor once (set in setup())
  const double h_u = uni_h, cutsq_u = uni_h * uni_h, mu2_u = 2.0 * uni_mu, gf_u = uni_gf;
  const double rc_u = uni_core_rc, w2_u = uni_core_w2;

  for (int ii = 0; ii < ld.inum; ii++) {
    const int i = ld.ilist[ii];
    const double *pi = pk + (bigint) i * L::STRIDE;
    const int itype = type[i];
    const double *cutsq_i = cutsq[itype];
    const double *cut_i = cut[itype];
    const double *mu_i = mu[itype];
    const double *gf_i = gradfac[itype];
    const double *rc_i = core_rc[itype];
    const double *w2_i = core_w2[itype];

    double xi[DIM], ui[DIM], uvi[DIM], fi[DIM];
    for (int d = 0; d < DIM; d++) {
      xi[d] = pi[L::X + d];
      ui[d] = pi[L::U + d];
      uvi[d] = pi[L::UV + d];
      fi[d] = 0.0;
    }
    const double press_i = pi[L::P];
    const double mr_i = pi[L::MR];
    const double m_i = pi[L::M];
    // i's factors of the pair terms, the same products as written in the loop
    // (-m_i m_j ... and 2 mu m_i/rho_i ...), taken once per i
    const double mneg_i = -m_i;
    const double visc_i = (UNIFORM ? mu2_u : 0.0) * mr_i;
    double drho_i = 0.0;

    const int *jlist = ld.firstneigh[i];
    const int jnum = ld.numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double *pj = pk + (bigint) j * L::STRIDE;

      // the sums start from their first term, not from 0.0 + (which the compiler must keep)
      double del[DIM];
      for (int d = 0; d < DIM; d++) del[d] = xi[d] - pj[L::X + d];
      double rsq = del[0] * del[0];
      for (int d = 1; d < DIM; d++) rsq += del[d] * del[d];
      const int jtype = UNIFORM ? 0 : type[j];
      const double cutsq_ij = UNIFORM ? cutsq_u : cutsq_i[jtype];
      if (rsq >= cutsq_ij) continue;

      const double h = UNIFORM ? h_u : cut_i[jtype];
      const double r = std::sqrt(rsq);
      const double dh = h - r;
      const double wfd = (UNIFORM ? gf_u : gf_i[jtype]) * dh * dh;

      double dv[DIM], dvv[DIM];
      for (int d = 0; d < DIM; d++) {
        dv[d] = ui[d] - pj[L::U + d];
        dvv[d] = MIRROR ? uvi[d] - pj[L::UV + d] : dv[d];
      }
      double vdotr = dv[0] * del[0];
      for (int d = 1; d < DIM; d++) vdotr += dv[d] * del[d];
      const double m_j = pj[L::M];
      double fpress = mneg_i * m_j * (press_i + pj[L::P]) * wfd;
      // the core: few pairs are inside it, so a branch
      const double rc = CORE ? (UNIFORM ? rc_u : rc_i[jtype]) : 0.0;
      double ecore = 0.0;
      if (CORE && r < rc) {
        const double k = (UNIFORM ? w2_u : w2_i[jtype]) * m_i * m_j / (m_i + m_j);
        fpress += k * (rc - r) / std::max(r, DMP::SPH_CORE_RMIN * rc);
        if (EVFLAG) ecore = 0.5 * k * (rc - r) * (rc - r);
      }
      const double fvisc = (UNIFORM ? visc_i : 2.0 * mu_i[jtype] * mr_i) * pj[L::MR] * wfd;

      double fij[3] = {0.0, 0.0, 0.0};
      for (int d = 0; d < DIM; d++) {
        fij[d] = del[d] * fpress + dvv[d] * fvisc;
        fi[d] += fij[d];
      }
      const double vw = vdotr * wfd;
      drho_i += m_j * vw;

      if (NEWTON || j < nlocal) {
        for (int d = 0; d < DIM; d++) f[j][d] -= fij[d];
        drho[j] += m_i * vw;
      }
      if (EVFLAG)
        ev_tally_xyz(i, j, nlocal, NEWTON, ecore, 0.0, fij[0], fij[1], fij[2], del[0], del[1],
                     DIM == 3 ? del[DIM - 1] : 0.0);
    }
    for (int d = 0; d < DIM; d++) f[i][d] += fi[d];
    drho[i] += drho_i;
  }
}

}    // namespace LAMMPS_NS

#endif
