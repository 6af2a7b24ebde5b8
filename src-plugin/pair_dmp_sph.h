/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: weakly compressible SPH with the Lucy kernel, the
   Tait equation of state, Morris viscosity and the continuity equation
   (Baksamawi et al. 2021, section 2.1.1; Morris, Fox & Zhu 1997).
   Doc: doc/pair_dmp_sph.md

   The style is in pair_dmp_sph.cpp (settings, coefficients, init, restart
   and data files, the dispatch of compute); its jobs each in a file:
   pair_dmp_sph_checks.cpp (the input checks), pair_dmp_sph_pack.cpp (the
   per-step records, dmp_sph_records.h), dmp_sph_prune.* (the pruned
   neighbour list), pair_dmp_sph_simd.cpp (which copy of the loop a CPU
   runs), pair_dmp_sph_loop.h (the loop and the kernel tables), and the
   copies per instruction set: pair_dmp_sph_loop.cpp (baseline x86-64) and
   pair_dmp_sph_avx.cpp (AVX2 and AVX-512, the four-pair loop).
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(dmp/sph,PairDMPSPH);
// clang-format on
#else

#ifndef DMP_PAIR_DMP_SPH_H
#define DMP_PAIR_DMP_SPH_H

#include "dmp_sph_prune.h"
#include "dmp_wall_mirror.h"

#include <vector>

namespace LAMMPS_NS {
namespace DMP {
  // the compiled loops of one instruction set, for the kernel tables (pair_dmp_sph_loop.h)
  template <int ISA> struct SPHLoopCopy;
}    // namespace DMP

class PairDMPSPH : public DMP::NoSlipPair {
 public:
  // the copies of the pair loop, by instruction set ('simd auto|baseline|avx2|avx512')
  enum { SIMD_AUTO, SIMD_BASELINE, SIMD_AVX2, SIMD_AVX512 };
  // one compiled pair loop, its template parameters fixed
  typedef void (PairDMPSPH::*Kernel)();

  PairDMPSPH(class LAMMPS *);
  ~PairDMPSPH() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void setup() override;

  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;

  double memory_usage() override;
  void *extract(const char *, int &) override;

 protected:
  // per type: equation of state, taken from the pair_coeff I I line
  double *rho0, *c0, *tait_b;
  int *has_eos;
  // per type pair: the coefficients as given, and what the loop uses
  double **rho0_ij, **c0_ij, **mu, **cut;
  double **gradfac;                // (1/r) dW/dr = gradfac (h - r)^2
  int uniform;                     // 1 if every set pair shares h and mu: no per-pair lookups
  double uni_h, uni_mu, uni_gf;    // their common values when uniform

  int no_sph_fix;    // no fix dmp/sph at all: warn when a run starts

  // the core (keyword 'core'): a repulsion k (rc - r) between two SPH particles closer than
  // rc = core_frac h, with k = (c0/h)^2 m_i m_j/(m_i + m_j). The Lucy kernel's pressure
  // force fades below h/3 and vanishes at r = 0, so without it two particles pressed
  // together (into one pocket of a particle wall) merge for good (doc/pair_dmp_sph.md)
  double core_frac;                   // rc / h; 0: no core
  double **core_rc, **core_w2;        // per type pair: rc and (c0/h)^2 (0: no core)
  double uni_core_rc, uni_core_w2;    // their common values when uniform

  // which compiled copy of the pair loop runs (pair_dmp_sph_simd.cpp): the one for the
  // baseline x86-64 the plugin is built for, or one for a newer instruction set, chosen
  // per rank at init (simd_request from 'simd auto|baseline|avx2|avx512')
  int simd_request, simd_path;
  int simd_logged;          // the choice was logged since the last pair_style line
  const Kernel *kernels;    // simd_path's table of compiled loops, indexed by DMP::sph_kernel_key()

  // the inner list: LAMMPS's half list pruned to the pairs closer than h + a margin
  // (pair_style keyword 'prune', dmp_sph_prune.h)
  double prune_frac;    // the margin / (smallest h); 0: the full list
  DMP::SPHPrunedList prune;

  // per-atom packed copy of what the pair loop reads (owned + ghost, dmp_sph_records.h),
  // refreshed once per step so the inner loop touches one cache line per j
  double *packed;
  int nmax_packed;

  // input checks (once per run, off the step loop; pair_dmp_sph_checks.cpp)
  int **computed;                          // init_one(i, j) was called this init: the pair is ours
  std::vector<double> mass_lo, mass_hi;    // per type: smallest and largest particle mass

  // reverse communication outside the mirror's: drho
  int pack_reverse_own(int, int, double *) override;
  void unpack_reverse_own(int, int *, double *) override;

  void allocate();

  // per step, before the loop (pair_dmp_sph_pack.cpp)
  void prepare_step();
  template <int DIM, int MIRROR>
  bool pack_records(int nall, double **uvisc, const double *prune_at);

  // the copy of the loop (pair_dmp_sph_simd.cpp)
  void choose_simd_path();
  static int simd_from_name(const char *name);
  static const char *simd_name(int path);

  // the loops (pair_dmp_sph_loop.h; the copies in pair_dmp_sph_loop.cpp and
  // pair_dmp_sph_avx.cpp), each template parameter a bit of DMP::sph_kernel_key()
  struct LoopData {
    double **f;
    double *drho;
    int nlocal;
    const double *packed;
    int inum;
    const int *ilist;
    const int *numneigh;
    int *const *firstneigh;
  };
  LoopData loop_data() const;
  template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
  void eval_baseline();
  template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE> void eval_avx2();
  template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE> void eval_avx512();
  template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE> void eval_body();
  template <int NEWTON, int MIRROR, int CORE> void eval_pairs4();
  template <int ISA> friend struct DMP::SPHLoopCopy;

  // input checks (pair_dmp_sph_checks.cpp)
  void report_bad_density();
  void check_overlaps();
  void find_type_masses();
  void check_spacing(int t);
  void check_removed_pairs();
};

}    // namespace LAMMPS_NS

#endif
#endif
