/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph. The equations (doc/pair_dmp_sph.md):

     f_i    = sum_j [ -m_i m_j (p_i/rho_i^2 + p_j/rho_j^2) F_ij r_ij
                      + 2 mu_ij m_i m_j / (rho_i rho_j) F_ij v_ij ]
     drho_i = sum_j m_j (v_ij . r_ij) F_ij

   with F_ij = (1/r) dW/dr of the Lucy kernel and v_ij built from the
   velocity estimate vest. Where the time goes, and why it is shaped so:
   - pressure p/rho^2 and m/rho are per particle, so they are computed once
     per particle per step (prepare_step), not once per pair;
   - the inner loop reads one packed record per neighbour (position,
     velocity estimate, p/rho^2, m/rho, m) instead of six scattered arrays;
   - dimension, newton and "all pairs share h and mu" are template
     parameters, so the 2D loop carries no z and no per-pair table lookups;
   - the loop is compiled twice more, for AVX2+FMA and AVX-512, and picked at
     run time ('simd auto'; the default stays the baseline copy, bit for bit
     the results of earlier builds): the plugin stays baseline x86-64, so one
     build runs on any x86-64 node, and still gets the node's FMA;
   - in those two copies, 2D scenes with one h and mu (the valve's) take four
     neighbours per pass in the lanes of one register (eval_pairs4): the
     scalar loop is bound by its instruction count, not by memory;
   - the density check is a flag folded into the packing loop; the atom is
     looked for only when the flag says one is bad; the same pass zeroes
     drho and measures how far the atoms moved since the list was pruned.
------------------------------------------------------------------------- */

#include "pair_dmp_sph.h"

#include "dmp_compat.h"
#include "dmp_input_checks.h"
#include "dmp_pair_restart.h"
#include "dmp_sph_kernel.h"
#include "dmp_wall_mirror.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;

namespace {
// packed record per atom: DIM positions, DIM velocity estimates, then
// p/rho^2, m/rho and m, and with mirror walls DIM velocities for the
// viscous term (the mirrored one for wall particles)
template <int DIM, int MIRROR> struct Layout {
  static constexpr int X = 0;
  static constexpr int U = DIM;
  static constexpr int P = 2 * DIM;
  static constexpr int MR = 2 * DIM + 1;
  static constexpr int M = 2 * DIM + 2;
  static constexpr int UV = MIRROR ? 2 * DIM + 3 : DIM;
  static constexpr int STRIDE = 2 * DIM + 3 + (MIRROR ? DIM : 0);
};
constexpr int MAX_STRIDE = Layout<3, 1>::STRIDE;

// valid densities are positive and finite; written with comparisons only, so
// that the packing loop folds it into a flag without a branch (NaN fails both)
inline bool density_ok(double r)
{
  return (r > 0.0) & (r <= std::numeric_limits<double>::max());
}

}    // namespace

// The copies of the pair loop for newer instruction sets: eval_body is forced
// inline into one wrapper per instruction set, so each is compiled for its own
// target while the rest of the plugin stays baseline x86-64. GCC and Clang
// only (target attribute, __builtin_cpu_supports); elsewhere only the baseline.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DMP_SIMD_X86 1
#define DMP_ALWAYS_INLINE inline __attribute__((always_inline))
#define DMP_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define DMP_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma")))
#include <immintrin.h>    // the four-pair loop of the AVX2 and AVX-512 copies
#else
#define DMP_SIMD_X86 0
#define DMP_ALWAYS_INLINE inline
#endif

namespace {
const char *const SIMD_NAMES[] = {"auto", "baseline", "avx2", "avx512"};

// the pruned list's margin by default, as a fraction of h: 0.04 h = 0.1 dx at h = 2.5 dx
// keeps about 9 of the 12 pairs per atom a skin of 0.2 h lists, and is pruned again after
// an atom has moved 0.45 of it (about every 45 steps of the paper's channel at 0.1 m/s)
constexpr double PRUNE_DEFAULT = 0.04;
// prune again before any atom has moved more than this fraction of the margin: a pair left
// out was farther than h + delta and is then still farther than h + 0.1 delta
constexpr double PRUNE_MOVE = 0.45;
// two SPH particles closer than this fraction of h (0.1 dx at h = 2.5 dx) have paired: the
// Lucy kernel's gradient vanishes at r = 0, so nothing parts them again (the pairing
// instability of bell-shaped kernels); the prune counts such pairs and warns once per run
constexpr double PAIRED = 0.04;
// a core must leave particles at their rest spacing untouched: its radius stays below this
// fraction of the spacing the mass and rho0 give (the valve's 0.25 dx is well inside)
constexpr double CORE_MAX_SPACING = 0.8;
// the core's force k (rc - r) del/r is taken with r at least this fraction of rc, so that two
// particles on top of each other get a finite push instead of 0/0
constexpr double CORE_RMIN = 1e-6;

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

/* ---------------------------------------------------------------------- */

PairDMPSPH::PairDMPSPH(LAMMPS *lmp) : NoSlipPair(lmp, "dmp/sph")
{
  restartinfo = 1;
  writedata = 1;
  single_enable = 0;
  one_coeff = 0;
  comm_reverse = MAX(1, DMP::WallMirror::REVERSE_SIZE);    // drho, or the mirror's sums
  rho0 = c0 = tait_b = nullptr;
  has_eos = nullptr;
  rho0_ij = c0_ij = mu = cut = gradfac = nullptr;
  core_rc = core_w2 = nullptr;
  core_frac = 0.0;
  uni_core_rc = uni_core_w2 = 0.0;
  uniform = 0;
  uni_h = uni_mu = uni_gf = 0.0;
  no_sph_fix = 0;
  simd_request = SIMD_BASELINE;
  simd_path = SIMD_BASELINE;
  simd_logged = 0;
  packed = nullptr;
  nmax_packed = 0;
  computed = nullptr;
  prune_frac = PRUNE_DEFAULT;
  prune_delta = 0.0;
  prune_firstneigh = nullptr;
  prune_numneigh = nullptr;
  prune_pairs = nullptr;
  prune_x = nullptr;
  prune_movedsq = 0.0;
  nmax_prune = nall_prune = 0;
  nmax_prune_pairs = 0;
  prune_ncalls = -1;
  // compute pair dmp/sph gives these: prunes, pairs kept, pairs in LAMMPS's list, pairs
  // closer than PAIRED h (sums over the ranks, at each rank's last prune)
  nextra = 5;
  pvector = prune_stats;
  for (double &v : prune_stats) v = 0.0;
  paired_warned = 0;
}

/* ---------------------------------------------------------------------- */

PairDMPSPH::~PairDMPSPH()
{
  memory->destroy(packed);
  memory->sfree(prune_firstneigh);
  memory->destroy(prune_numneigh);
  memory->destroy(prune_pairs);
  memory->destroy(prune_x);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(rho0);
    memory->destroy(c0);
    memory->destroy(tait_b);
    memory->destroy(has_eos);
    memory->destroy(rho0_ij);
    memory->destroy(c0_ij);
    memory->destroy(mu);
    memory->destroy(cut);
    memory->destroy(gradfac);
    memory->destroy(core_rc);
    memory->destroy(core_w2);
    memory->destroy(computed);
  }
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(rho0, n + 1, "pair:rho0");
  memory->create(c0, n + 1, "pair:c0");
  memory->create(tait_b, n + 1, "pair:tait_b");
  memory->create(has_eos, n + 1, "pair:has_eos");
  memory->create(rho0_ij, n + 1, n + 1, "pair:rho0_ij");
  memory->create(c0_ij, n + 1, n + 1, "pair:c0_ij");
  memory->create(mu, n + 1, n + 1, "pair:mu");
  memory->create(cut, n + 1, n + 1, "pair:cut");
  memory->create(gradfac, n + 1, n + 1, "pair:gradfac");
  memory->create(core_rc, n + 1, n + 1, "pair:core_rc");
  memory->create(core_w2, n + 1, n + 1, "pair:core_w2");
  memory->create(computed, n + 1, n + 1, "pair:computed");
  for (int i = 0; i <= n; i++) {
    rho0[i] = c0[i] = tait_b[i] = 0.0;
    has_eos[i] = 0;
    for (int j = 0; j <= n; j++) {
      setflag[i][j] = 0;
      computed[i][j] = 0;
      rho0_ij[i][j] = c0_ij[i][j] = mu[i][j] = cut[i][j] = gradfac[i][j] = 0.0;
      core_rc[i][j] = core_w2[i][j] = 0.0;
    }
  }
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::settings(int narg, char **arg)
{
  // 'simd' is this style's own keyword; 'noslip' goes on to the parser shared with dmp/fsi.
  // The default is the baseline copy: the faster copies round differently (fused
  // multiply-adds), which chaotic runs such as the valve amplify, so a deck opts in to
  // them and keeps bit-identical results with earlier builds and across machines otherwise
  std::vector<char *> noslip_args;
  simd_request = SIMD_BASELINE;
  prune_frac = PRUNE_DEFAULT;
  core_frac = 0.0;
  // 'prune' and 'core' both take a fraction of h in (0, 1), or 'no' (0): one parser, with
  // what the value is, its usual value and what 'no' means in its messages
  auto fraction_or_no = [&](int iarg, const char *what, const std::string &usual,
                            const char *no_means) {
    const char *key = arg[iarg];
    if (iarg + 2 > narg)
      error->all(FLERR,
                 "pair_style dmp/sph: keyword '{}' needs a value: {} as a fraction of h ({}), "
                 "or 'no' {}",
                 key, what, usual, no_means);
    if (strcmp(arg[iarg + 1], "no") == 0) return 0.0;
    const double value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (!(value > 0.0 && value < 1.0))
      error->all(FLERR,
                 "pair_style dmp/sph: {} {} must be a fraction of h in (0, 1) ({}; {}), or "
                 "'{} no' {}",
                 key, arg[iarg + 1], what, usual, key, no_means);
    return value;
  };
  for (int iarg = 0; iarg < narg; iarg += 2) {
    if (utils::strmatch(arg[iarg], "^core$")) {
      core_frac =
          fraction_or_no(iarg, "the radius of the core repulsion between SPH particles",
                         "the valve uses 0.1, 0.25 dx at h = 2.5 dx", "for none, the default");
    } else if (utils::strmatch(arg[iarg], "^prune$")) {
      prune_frac =
          fraction_or_no(iarg, "the margin of the pruned neighbour list",
                         fmt::format("default {}", PRUNE_DEFAULT), "for LAMMPS's full list");
    } else if (utils::strmatch(arg[iarg], "^simd$")) {
      if (iarg + 2 > narg)
        error->all(FLERR,
                   "pair_style dmp/sph: keyword 'simd' needs a value: 'auto', 'baseline' (the "
                   "default), 'avx2' or 'avx512'");
      const std::string value = arg[iarg + 1];
      int request = -1;
      for (int k = 0; k < 4; k++)
        if (value == SIMD_NAMES[k]) request = k;
      if (request < 0)
        error->all(FLERR,
                   "pair_style dmp/sph: simd value '{}' is not 'auto', 'baseline', 'avx2' or "
                   "'avx512'; use 'simd auto' to take the fastest copy of the pair loop this CPU "
                   "runs",
                   value);
      simd_request = request;
    } else if (utils::strmatch(arg[iarg], "^noslip$")) {
      noslip_args.push_back(arg[iarg]);
      if (iarg + 1 < narg) noslip_args.push_back(arg[iarg + 1]);
    } else
      error->all(FLERR,
                 "pair_style dmp/sph: unknown keyword '{}'; the keywords are 'noslip "
                 "plain|mirror', 'simd auto|baseline|avx2|avx512', 'prune FRACTION|no' and "
                 "'core FRACTION|no' (the SPH parameters go in 'pair_coeff I J rho0 c0 mu h')",
                 arg[iarg]);
  }
  parse_noslip((int) noslip_args.size(), noslip_args.data(), false,
               "the SPH parameters go in 'pair_coeff I J rho0 c0 mu h'");
  simd_logged = 0;
}

/* ----------------------------------------------------------------------
   the copy of the pair loop this rank runs. A forced path the CPU cannot
   run stops the run (per rank: ranks may sit on different nodes); the
   choice is logged once after each pair_style line, as rank 0 made it.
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
}

/* ----------------------------------------------------------------------
   pair_coeff I J rho0 c0 mu h   (the order of sph/taitwater/morris)
------------------------------------------------------------------------- */

void PairDMPSPH::coeff(int narg, char **arg)
{
  if (narg != 6)
    error->all(FLERR,
               "pair_coeff for dmp/sph needs 6 values 'I J rho0 c0 mu h', got {}; example: "
               "pair_coeff 1 1 1056 10 0.0035 2.5e-4",
               narg);
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  const double rho0_one = utils::numeric(FLERR, arg[2], false, lmp);
  const double c0_one = utils::numeric(FLERR, arg[3], false, lmp);
  const double mu_one = utils::numeric(FLERR, arg[4], false, lmp);
  const double h_one = utils::numeric(FLERR, arg[5], false, lmp);

  if (!(rho0_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/sph: rest density rho0 = {} must be > 0", arg[0],
               arg[1], rho0_one);
  if (!(c0_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/sph: sound speed c0 = {} must be > 0", arg[0],
               arg[1], c0_one);
  if (!(mu_one >= 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/sph: dynamic viscosity mu = {} must be >= 0",
               arg[0], arg[1], mu_one);
  if (!(h_one > 0.0))
    error->all(FLERR,
               "pair_coeff {} {} for dmp/sph: kernel support radius h = {} must be > 0 "
               "(h is the support, W = 0 for r >= h; the paper uses h = 2.5 dx)",
               arg[0], arg[1], h_one);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      rho0_ij[i][j] = rho0_one;
      c0_ij[i][j] = c0_one;
      mu[i][j] = mu_one;
      cut[i][j] = h_one;
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0)
    error->all(FLERR, "pair_coeff {} {} for dmp/sph selects no type pair with I <= J", arg[0],
               arg[1]);
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::init_style()
{
  if (domain->dimension != 2 && domain->dimension != 3)
    error->all(FLERR, "pair_style dmp/sph works in 2D or 3D only");
  DMP::check_force_units(lmp, "pair_style dmp/sph");
  DMP::check_masses(lmp, "pair_style dmp/sph");
  state = DMP::find_sph_state(lmp, "pair_style dmp/sph");
  // each instance clears and accumulates drho: two would overwrite each other
  // (pair_match returns the n-th sub-style, or the only one for any n)
  if (force->pair_match("dmp/sph", 1, 1) != force->pair_match("dmp/sph", 1, 2))
    error->all(FLERR,
               "pair_style dmp/sph may appear only once under pair_style hybrid: it owns "
               "the density rate drho; give all SPH type pairs to one dmp/sph sub-style");

  // which atoms carry a velocity estimate: those integrated by a fix
  // dmp/sph that moves them. Every other atom (walls, LSM particles moved
  // by fix nve, ...) enters the viscous term with its current velocity v.
  int nsph = 0;
  vest_groupbit = DMP::moving_sph_groupbit(lmp, &nsph);
  no_sph_fix = (nsph == 0);

  // which pairs and types are ours is re-learnt from the init_one calls that follow (under
  // pair_style hybrid only the pairs given to this sub-style get one); for valid input
  // init_one sets the same values again
  for (int i = 0; i <= atom->ntypes; i++) {
    rho0[i] = c0[i] = tait_b[i] = 0.0;
    has_eos[i] = 0;
    for (int j = 0; j <= atom->ntypes; j++) computed[i][j] = 0;
  }
  find_type_masses();
  choose_simd_path();
  mirror->invalidate();
  neighbor->request(this, instance_me);
}

/* ---------------------------------------------------------------------- */

double PairDMPSPH::init_one(int i, int j)
{
  if (setflag[i][j] == 0)
    error->all(FLERR,
               "pair_style dmp/sph: no pair_coeff for types {} {}; add 'pair_coeff {} {} rho0 "
               "c0 mu h' (there is no mixing rule for SPH coefficients)",
               i, j, i, j);
  // the equation of state belongs to a type: take it from the I I line
  for (int t : {i, j}) {
    if (!setflag[t][t]) {
      error->all(FLERR,
                 "pair_style dmp/sph: type {} has no 'pair_coeff {} {} rho0 c0 mu h' line, which "
                 "sets its equation of state",
                 t, t, t);
    }
    rho0[t] = rho0_ij[t][t];
    c0[t] = c0_ij[t][t];
    tait_b[t] = DMP::tait_b(rho0[t], c0[t]);
    has_eos[t] = 1;
  }
  computed[i][j] = 1;
  if (i == j) check_spacing(i);
  if (i != j && comm->me == 0 &&
      (rho0_ij[i][j] != rho0[i] || rho0_ij[i][j] != rho0[j] || c0_ij[i][j] != c0[i] ||
       c0_ij[i][j] != c0[j]))
    error->warning(FLERR,
                   "pair_coeff {} {} for dmp/sph: rho0 and c0 of a cross pair are not used; each "
                   "type's equation of state comes from its own 'pair_coeff I I' line",
                   i, j);

  gradfac[i][j] = gradfac[j][i] = DMP::lucy_gradfac(domain->dimension, cut[i][j]);
  // the core's stiffness: omega = c0/h for the pair, the acoustic frequency the time step
  // already resolves (fix dmp/sph checks dt against h/c0), so the core adds no limit of its own
  const double c0_pair = std::max(c0[i], c0[j]);
  core_rc[i][j] = core_rc[j][i] = core_frac * cut[i][j];
  core_w2[i][j] = core_w2[j][i] = core_frac > 0.0 ? (c0_pair / cut[i][j]) * (c0_pair / cut[i][j])
                                                  : 0.0;
  cut[j][i] = cut[i][j];
  mu[j][i] = mu[i][j];
  rho0_ij[j][i] = rho0_ij[i][j];
  c0_ij[j][i] = c0_ij[i][j];
  return cut[i][j];
}

/* ----------------------------------------------------------------------
   once per run, after init_one: detect the common case where every pair
   this style handles has the same h and mu
------------------------------------------------------------------------- */

void PairDMPSPH::setup()
{
  check_removed_pairs();

  // warned here, at the start of a run, not at every init (create_bonds,
  // write_data, ... also init the pair style, before the fixes exist)
  if (no_sph_fix && comm->me == 0)
    error->warning(FLERR,
                   "pair_style dmp/sph without any fix dmp/sph: densities will not "
                   "evolve and no SPH particle moves with its velocity estimate");

  uniform = 1;
  uni_h = uni_mu = uni_gf = -1.0;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (!setflag[i][j]) continue;
      if (uni_h < 0.0) {
        uni_h = cut[i][j];
        uni_mu = mu[i][j];
        uni_gf = gradfac[i][j];
        uni_core_rc = core_rc[i][j];
        uni_core_w2 = core_w2[i][j];
      } else if (cut[i][j] != uni_h || mu[i][j] != uni_mu || core_w2[i][j] != uni_core_w2)
        uniform = 0;
    }

  // the pruned list's margin, from the smallest h of the pairs this style computes; none
  // where it would not be below the skin (then LAMMPS's own list is as short)
  double hmin = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (computed[i][j]) hmin = std::min(hmin, cut[i][j]);
  prune_delta = (prune_frac > 0.0 && std::isfinite(hmin)) ? prune_frac * hmin : 0.0;
  if (prune_delta >= neighbor->skin) prune_delta = 0.0;
  prune_ncalls = -1;
  for (double &v : prune_stats) v = 0.0;
  paired_warned = 0;
}

/* ----------------------------------------------------------------------
   the pruned list must be made again: LAMMPS built a new list (atom
   indices, ghosts and pairs all change then), or an atom moved more than
   PRUNE_MOVE prune_delta since the last prune. Ghosts count with their
   own positions, which the forward communication has brought up to date.
------------------------------------------------------------------------- */

// the atoms are those of the last prune: LAMMPS has not rebuilt its list since (nor moved
// atoms between ranks or changed the ghosts), so prune_x lines up with x
bool PairDMPSPH::prune_same_atoms() const
{
  return prune_ncalls == neighbor->ncalls && atom->nlocal + atom->nghost == nall_prune;
}

bool PairDMPSPH::prune_is_stale() const
{
  if (!prune_same_atoms()) return true;
  // the largest displacement since the prune, found by this step's packing pass
  const double limsq = PRUNE_MOVE * PRUNE_MOVE * prune_delta * prune_delta;
  return prune_movedsq > limsq;
}

/* ----------------------------------------------------------------------
   keep of LAMMPS's half list the pairs closer than h + prune_delta, in
   its order, and remember where every atom was
------------------------------------------------------------------------- */

void PairDMPSPH::prune_list()
{
  const int nall = atom->nlocal + atom->nghost;
  const int dim = domain->dimension;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *type = atom->type;
  double **x = atom->x;

  bigint total = 0;
  for (int ii = 0; ii < inum; ii++) total += list->numneigh[ilist[ii]];
  if (total > nmax_prune_pairs) {
    nmax_prune_pairs = total;
    memory->destroy(prune_pairs);
    memory->create(prune_pairs, nmax_prune_pairs, "pair:prune_pairs");
  }
  if (atom->nmax > nmax_prune) {
    nmax_prune = atom->nmax;
    memory->sfree(prune_firstneigh);
    memory->destroy(prune_numneigh);
    memory->destroy(prune_x);
    prune_firstneigh =
        (int **) memory->smalloc((bigint) nmax_prune * sizeof(int *), "pair:prune_firstneigh");
    memory->create(prune_numneigh, nmax_prune, "pair:prune_numneigh");
    memory->create(prune_x, (bigint) nmax_prune * 3, "pair:prune_x");
  }

  int *next = prune_pairs;
  // with newton off a pair across two ranks is in both ranks' lists: half a pair each
  const int nlocal = atom->nlocal;
  const bool newton = force->newton_pair;
  const bool core = core_frac > 0.0;
  auto share = [&](int j) {
    return (newton || j < nlocal) ? 1.0 : 0.5;
  };
  double paired = 0.0, in_core = 0.0;
  int pi = -1, pj = -1;
  double pr = 0.0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    prune_firstneigh[i] = next;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double rsq = 0.0;
      for (int d = 0; d < dim; d++) rsq += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
      const double h = cut[itype][type[j]];
      const double reach = h + prune_delta;
      if (rsq < reach * reach) *next++ = jlist[jj];
      // rare: the share of a pair is only worked out when one is counted
      const double rc = core ? core_rc[itype][type[j]] : 0.0;
      if (rsq < rc * rc) in_core += share(j);
      if (rsq < PAIRED * PAIRED * h * h && has_eos[itype] && has_eos[type[j]]) {
        if (paired == 0.0) {
          pi = i;
          pj = j;
          pr = std::sqrt(rsq);
        }
        paired += share(j);
      }
    }
    prune_numneigh[i] = (int) (next - prune_firstneigh[i]);
  }
  prune_stats[3] = paired;
  prune_stats[4] = in_core;
  if (paired > 0.0 && !paired_warned) {
    paired_warned = 1;
    error->warning(FLERR,
                   "pair_style dmp/sph: {} pair(s) of SPH particles closer than {} h on MPI rank "
                   "{} at step {} (atoms {} and {}, {:.3g} apart): they have paired, and the "
                   "Lucy kernel, whose gradient vanishes at r = 0, will not part them again. "
                   "Next to a solid this is the fluid pressed into a pocket of the 12-6 "
                   "repulsion; {} (see doc/pair_dmp_sph.md, 'Paired particles'; warned once "
                   "per run)",
                   (bigint) std::ceil(paired), PAIRED, comm->me, update->ntimestep, atom->tag[pi],
                   atom->tag[pj], pr,
                   core_frac > 0.0 ? "the core is on, so they were pushed together harder than "
                                     "it holds: check the time step and the forces"
                                   : "pair_style dmp/sph's keyword 'core 0.1' keeps them apart");
  }
  for (int i = 0; i < nall; i++)
    for (int d = 0; d < dim; d++) prune_x[(bigint) i * dim + d] = x[i][d];
  nall_prune = nall;
  prune_ncalls = neighbor->ncalls;
  prune_stats[0] += 1.0;
  prune_stats[1] = (double) (next - prune_pairs);
  prune_stats[2] = (double) total;
}

/* ----------------------------------------------------------------------
   per type, the smallest and largest particle mass: the type's mass, or
   with per-atom masses those of its atoms (none: +inf / 0, no check)
------------------------------------------------------------------------- */

void PairDMPSPH::find_type_masses()
{
  const int n = atom->ntypes;
  mass_lo.assign(n + 1, std::numeric_limits<double>::infinity());
  mass_hi.assign(n + 1, 0.0);
  if (!atom->rmass_flag) {
    for (int t = 1; t <= n; t++)
      if (atom->mass_setflag[t]) mass_lo[t] = mass_hi[t] = atom->mass[t];
    return;
  }
  std::vector<double> lo(mass_lo), hi(mass_hi);
  for (int i = 0; i < atom->nlocal; i++) {
    const int t = atom->type[i];
    lo[t] = std::min(lo[t], atom->rmass[i]);
    hi[t] = std::max(hi[t], atom->rmass[i]);
  }
  MPI_Allreduce(lo.data(), mass_lo.data(), n + 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(hi.data(), mass_hi.data(), n + 1, MPI_DOUBLE, MPI_MAX, world);
}

/* ----------------------------------------------------------------------
   h of type t against the particle spacing its mass and rest density
   imply, dx = (m/rho0)^(1/dim) (m = rho0 dx^dim per particle): below 1.2
   dx a particle has no or almost no neighbours within h (none at all on a
   square lattice for h <= dx); above 10 dx no SPH resolution is meant, and
   the usual cause is a mass for the other dimension or in other units.
   Checked in init_one, before a huge h makes LAMMPS build ghost atoms.
------------------------------------------------------------------------- */

static constexpr double H_MIN_SPACINGS = 1.2;
static constexpr double H_MAX_SPACINGS = 10.0;

void PairDMPSPH::check_spacing(int t)
{
  if (t >= (int) mass_lo.size() || !(mass_hi[t] > 0.0) || !(rho0_ij[t][t] > 0.0)) return;
  const int dim = domain->dimension;
  const double h = cut[t][t], r0 = rho0_ij[t][t];
  auto spacing = [&](double m) {
    return dim == 2 ? std::sqrt(m / r0) : std::cbrt(m / r0);
  };
  const double dx_hi = spacing(mass_hi[t]), dx_lo = spacing(mass_lo[t]);
  const char *rule = dim == 2 ? "rho0 dx^2 per particle in 2D" : "rho0 dx^3 per particle in 3D";
  if (h < H_MIN_SPACINGS * dx_hi)
    error->all(FLERR,
               "pair_coeff {} {} for dmp/sph: kernel support radius h = {:.6g} is only {:.3g} "
               "particle spacings: type {}'s mass and rest density give a spacing "
               "(m/rho0)^(1/{}) = {:.6g} (m = {:.6g}, rho0 = {:.6g}), and with h below {} "
               "spacings a particle has no or almost no neighbours within h. Give h = 2 to 3 "
               "spacings (the paper: h = 2.5 dx); if h is right, check the mass ({}) and rho0",
               t, t, h, h / dx_hi, t, dim, dx_hi, mass_hi[t], r0, H_MIN_SPACINGS, rule);
  if (h > H_MAX_SPACINGS * dx_lo)
    error->all(FLERR,
               "pair_coeff {} {} for dmp/sph: kernel support radius h = {:.6g} is {:.3g} "
               "particle spacings: type {}'s mass and rest density give a spacing "
               "(m/rho0)^(1/{}) = {:.6g} (m = {:.6g}, rho0 = {:.6g}), and no SPH resolution "
               "uses more than {} (the paper: h = 2.5 dx). Check the mass ({}), rho0 (mass per "
               "volume, in the units of the mass) and h (a distance, not a multiple of dx)",
               t, t, h, h / dx_lo, t, dim, dx_lo, mass_lo[t], r0, H_MAX_SPACINGS, rule);
  if (core_frac * h >= CORE_MAX_SPACING * dx_lo)
    error->all(FLERR,
               "pair_style dmp/sph: core {} gives type {} a core radius {:.6g} = {:.3g} of its "
               "particle spacing {:.6g} (h = {:.6g}): the core would push apart particles at "
               "their rest spacing. Give a core below {} spacings, 'core {:.3g}' or less (the "
               "valve: core 0.1 at h = 2.5 dx, 0.25 dx)",
               core_frac, t, core_frac * h, core_frac * h / dx_lo, dx_lo, h, CORE_MAX_SPACING,
               0.5 * CORE_MAX_SPACING * dx_lo / h);
}

/* ----------------------------------------------------------------------
   at a run start: nothing may remove pairs between fluid particles and
   the other SPH particles without a word, neither pair_style hybrid (the
   pair given to another sub-style or none) nor neigh_modify exclude; and
   the neighbour skin must be a fraction of h (LAMMPS's default in units
   si, 1 mm, is many times the paper's h)
------------------------------------------------------------------------- */

void PairDMPSPH::check_removed_pairs()
{
  const int n = atom->ntypes;
  double hmax = 0.0;
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++)
      if (computed[i][j]) hmax = std::max(hmax, cut[i][j]);
  if (hmax > 0.0 && neighbor->skin > hmax)
    error->all(FLERR,
               "pair_style dmp/sph: neighbor skin {:.6g} is {:.3g} times the largest kernel "
               "support h = {:.6g}: the neighbour lists would hold many times the pairs that "
               "interact, which slows the run or stops it with 'Neighbor list overflow' "
               "(LAMMPS's default skin is 0.001 in units si, 0.1 in cgs); set a skin of a "
               "fraction of h, e.g. 'neighbor {:.3g} bin' (0.2 h, as the decks use)",
               neighbor->skin, neighbor->skin / hmax, hmax, 0.2 * hmax);

  const std::vector<int> presence = DMP::type_presence(lmp, vest_groupbit);
  auto fluid = [&](int t) {
    return (presence[t] & 1) != 0;
  };
  auto present = [&](int t) {
    return (presence[t] & 2) != 0;
  };
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++)
      if (has_eos[i] && has_eos[j] && !computed[i][j] &&
          ((fluid(i) && present(j)) || (fluid(j) && present(i))))
        error->all(FLERR,
                   "pair_style dmp/sph: types {} and {} both have an equation of state (their "
                   "'pair_coeff I I' lines of dmp/sph), but dmp/sph does not compute the pair {} "
                   "{} (under pair_style hybrid: 'pair_coeff {} {} none', or the pair given to "
                   "another sub-style only), and type {} holds fluid particles: they would not "
                   "see those neighbours (no pressure, viscosity or density rate between them); "
                   "give the pair to dmp/sph, 'pair_coeff {} {} dmp/sph rho0 c0 mu h'",
                   i, j, i, j, i, j, fluid(i) ? i : j, i, j);
  DMP::check_exclusions(lmp, "pair_style dmp/sph", computed, has_eos, vest_groupbit, presence);
}

/* ----------------------------------------------------------------------
   per-step preparation, before the pair loop:
   zero drho, give non-SPH-integrated atoms vest = v, bring ghosts' rho and
   vest up to date, build the mirrored wall velocities if asked, then pack
   what the loop reads.
------------------------------------------------------------------------- */

void PairDMPSPH::prepare_step()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int dim = domain->dimension;

  // walls: the SPH atoms no moving fix dmp/sph integrates
  // with mirror walls, uvisc holds the walls' (and the ghosts') rows; the fluid takes vest
  double **uvisc = viscous_velocities(cut, has_eos, true);

  if (atom->nmax > nmax_packed) {
    nmax_packed = atom->nmax;
    memory->destroy(packed);
    memory->create(packed, (bigint) nmax_packed * MAX_STRIDE, "pair:packed");
  }

  // the pruned list's positions, where the atoms are the same as at the prune: the packing
  // pass then also finds how far they have moved since (prune_is_stale)
  const double *px = (prune_delta > 0.0 && prune_same_atoms()) ? prune_x : nullptr;
  bool all_ok;
  if (noslip == NOSLIP_MIRROR)
    all_ok = (dim == 2) ? pack_records<2, 1>(nall, uvisc, px) : pack_records<3, 1>(nall, uvisc, px);
  else
    all_ok = (dim == 2) ? pack_records<2, 0>(nall, uvisc, px) : pack_records<3, 0>(nall, uvisc, px);
  // what a bad density packed is never read: the run stops here
  if (!all_ok) report_bad_density();
}

/* ----------------------------------------------------------------------
   prepare_step's packing of every atom's record (owned and ghost; the
   ghosts' rho and vest are valid after the forward communication), with
   the dimension and the wall model known: this pass over all atoms is a
   tenth of the pair time, so it reads flat arrays and branches on the type
   only. It also zeroes drho, and with prune_at (the positions at the last
   prune) keeps the largest squared displacement since in prune_movedsq.
   Returns whether every SPH density is positive and finite.
------------------------------------------------------------------------- */

template <int DIM, int MIRROR>
bool PairDMPSPH::pack_records(int nall, double **uvisc, const double *prune_at)
{
  using L = Layout<DIM, MIRROR>;
  const double *__restrict rho = DMP::state_rho(atom, state);
  double *__restrict drho = DMP::state_drho(atom, state);
  const double *__restrict vest = nall ? DMP::state_vest(atom, state)[0] : nullptr;
  const double *__restrict x = nall ? atom->x[0] : nullptr;
  const int *__restrict type = atom->type;
  const int *__restrict mask = atom->mask;
  const double *__restrict rmass = atom->rmass;
  const double *__restrict mass = atom->mass;
  const int nlocal = atom->nlocal;
  double *__restrict pk = packed;
  const double *__restrict x0 = prune_at;
  bool all_ok = true;
  double movedsq = 0.0;
  for (int i = 0; i < nall; i++) {
    double *__restrict p = pk + (bigint) i * L::STRIDE;
    const int t = type[i];
    const double m = rmass ? rmass[i] : mass[t];
    for (int d = 0; d < DIM; d++) {
      p[L::X + d] = x[3 * i + d];
      p[L::U + d] = vest[3 * i + d];
    }
    if (x0) {
      double dsq = 0.0;
      for (int d = 0; d < DIM; d++) {
        const double dd = x[3 * i + d] - x0[(bigint) i * DIM + d];
        dsq += dd * dd;
      }
      movedsq = std::max(movedsq, dsq);
    }
    drho[i] = 0.0;    // the pair loop's sums start here
    if (has_eos[t]) {
      const double r = rho[i];
      all_ok &= density_ok(r);
      p[L::P] = DMP::tait_pressure(r, rho0[t], tait_b[t]) / (r * r);
      p[L::MR] = m / r;
    } else {
      p[L::P] = 0.0;
      p[L::MR] = 0.0;
    }
    p[L::M] = m;
    if (MIRROR) {
      // the fluid's own vest; the walls' (and the ghosts') rows the mirror built
      const bool ghost_or_wall = i >= nlocal ||
          DMP::WallMirror::is_wall(t, mask[i], has_eos, vest_groupbit);
      const double *u = ghost_or_wall ? uvisc[i] : vest + 3 * i;
      for (int d = 0; d < DIM; d++) p[L::UV + d] = u[d];
    }
  }
  prune_movedsq = movedsq;
  return all_ok;
}

/* ----------------------------------------------------------------------
   the first SPH atom (owned or ghost) with a density that is not positive
   and finite, named in the error; only called when prepare_step found one
------------------------------------------------------------------------- */

void PairDMPSPH::report_bad_density()
{
  const double *rho = DMP::state_rho(atom, state);
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) {
    const int t = atom->type[i];
    if (has_eos[t] && !density_ok(rho[i]))
      error->one(FLERR,
                 "pair_style dmp/sph: atom {} (type {}) has density {}; set the initial density "
                 "(dmp_sph_state section of the data file or 'set ... d_rho'), or reduce the "
                 "time step if it was valid before",
                 atom->tag[i], t, rho[i]);
  }
  error->one(FLERR, "pair_style dmp/sph: a density check failed, but no atom has a bad density");
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  prepare_step();
  if (update->setupflag) check_overlaps();
  if (prune_delta > 0.0 && prune_is_stale()) prune_list();

  const int newton = force->newton_pair;
  // tally per pair whenever LAMMPS asks for energy/virial: fdotr covers the
  // global virial only, per-atom virials (compute stress/atom) need the tally
  const bool ev = evflag;
  // the core's copies of the loop only when it is on: without it the loop is what it was
  const bool core = core_frac > 0.0;
  const int use_mirror = (noslip == NOSLIP_MIRROR);
  // clang-format off
  if (domain->dimension == 2) {
    if (newton) {
      if (uniform) { if (use_mirror) eval_path<2,1,1,1>(ev, core); else eval_path<2,1,1,0>(ev, core); }
      else         { if (use_mirror) eval_path<2,1,0,1>(ev, core); else eval_path<2,1,0,0>(ev, core); }
    } else {
      if (uniform) { if (use_mirror) eval_path<2,0,1,1>(ev, core); else eval_path<2,0,1,0>(ev, core); }
      else         { if (use_mirror) eval_path<2,0,0,1>(ev, core); else eval_path<2,0,0,0>(ev, core); }
    }
  } else {
    if (newton) {
      if (uniform) { if (use_mirror) eval_path<3,1,1,1>(ev, core); else eval_path<3,1,1,0>(ev, core); }
      else         { if (use_mirror) eval_path<3,1,0,1>(ev, core); else eval_path<3,1,0,0>(ev, core); }
    } else {
      if (uniform) { if (use_mirror) eval_path<3,0,1,1>(ev, core); else eval_path<3,0,1,0>(ev, core); }
      else         { if (use_mirror) eval_path<3,0,0,1>(ev, core); else eval_path<3,0,0,0>(ev, core); }
    }
  }
  // clang-format on

  if (newton) DMP::reverse_comm(comm, this);
  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   at the setup of a run: two SPH particles closer than OVERLAP h are the
   same particle twice (a duplicated lattice or data line). Their kernel
   gradient vanishes, so nothing would push them apart and the run would
   carry twice the mass at one point without a sign; stop instead.
------------------------------------------------------------------------- */

static constexpr double OVERLAP = 1e-3;

void PairDMPSPH::check_overlaps()
{
  double **x = atom->x;
  const int *type = atom->type;
  const int dim = domain->dimension;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double rsq = 0.0;
      for (int d = 0; d < dim; d++) rsq += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
      const double hmin = OVERLAP * cut[type[i]][type[j]];
      if (rsq < hmin * hmin)
        error->one(FLERR,
                   "pair_style dmp/sph: atoms {} and {} start {:.3g} apart, below {} h = {:.3g}: "
                   "the same particle twice (a duplicated lattice or data line); remove the "
                   "copies (e.g. 'delete_atoms overlap {:.3g} all all') or fix the data file",
                   atom->tag[i], atom->tag[j], sqrt(rsq), OVERLAP, hmin, 10.0 * hmin);
    }
  }
}

/* ---------------------------------------------------------------------- */

// what the pair loops read of the atoms and the list, taken into locals once per call (the
// stores into f and drho could alias the members, which would be reloaded for every
// neighbour); the list is the pruned one where there is one (the same pairs within h, in the
// same order), else LAMMPS's
PairDMPSPH::LoopData PairDMPSPH::loop_data() const
{
  const bool pruned = prune_delta > 0.0;
  return {atom->f,
          DMP::state_drho(atom, state),
          atom->nlocal,
          packed,
          list->inum,
          list->ilist,
          pruned ? prune_numneigh : list->numneigh,
          pruned ? prune_firstneigh : list->firstneigh};
}

// the branches on evflag and the core, outside the loop; then the copy this rank runs
template <int DIM, int NEWTON, int UNIFORM, int MIRROR>
void PairDMPSPH::eval_path(const bool evflag_, const bool core_)
{
  if (evflag_) {
    if (core_)
      eval_isa<DIM, NEWTON, UNIFORM, MIRROR, 1, 1>();
    else
      eval_isa<DIM, NEWTON, UNIFORM, MIRROR, 1, 0>();
  } else {
    if (core_)
      eval_isa<DIM, NEWTON, UNIFORM, MIRROR, 0, 1>();
    else
      eval_isa<DIM, NEWTON, UNIFORM, MIRROR, 0, 0>();
  }
}

template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
void PairDMPSPH::eval_isa()
{
#if DMP_SIMD_X86
  if (simd_path == SIMD_AVX512) return eval_avx512<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();
  if (simd_path == SIMD_AVX2) return eval_avx2<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();
#endif
  eval_body<DIM, NEWTON, UNIFORM, MIRROR, EVFLAG, CORE>();    // the baseline copy, inlined here
}

#if DMP_SIMD_X86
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
#endif

// EVFLAG is a template parameter so that the loop of ordinary steps holds no
// call to ev_tally_xyz, across which the per-i values would be spilled; CORE so
// that a loop without the core holds none of its work
template <int DIM, int NEWTON, int UNIFORM, int MIRROR, int EVFLAG, int CORE>
DMP_ALWAYS_INLINE void PairDMPSPH::eval_body()
{
  using L = Layout<DIM, MIRROR>;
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
        fpress += k * (rc - r) / std::max(r, CORE_RMIN * rc);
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

#if DMP_SIMD_X86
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
   are computed and not added. Four lanes and not eight: an atom has about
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
  using L = Layout<2, MIRROR>;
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
  const __m256d rmin = _mm256_set1_pd(CORE_RMIN * uni_core_rc);
  const __m256d w2 = _mm256_set1_pd(uni_core_w2);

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
      const int lanes = _mm256_movemask_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ)) & ((1 << n) - 1);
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
      const __m256d fx = _mm256_add_pd(_mm256_mul_pd(dx, fpress), _mm256_mul_pd(dvvx, fvisc));
      const __m256d fy = _mm256_add_pd(_mm256_mul_pd(dy, fpress), _mm256_mul_pd(dvvy, fvisc));
      const __m256d vw = _mm256_mul_pd(vdotr, wfd);
      alignas(32) double dr_i[4], dr_j[4];
      _mm256_store_pd(dr_i, _mm256_mul_pd(mj, vw));
      _mm256_store_pd(dr_j, _mm256_mul_pd(mi, vw));
      // lanes 0 and 2 in f02, 1 and 3 in f13, each as (fx, fy)
      const __m256d f02 = _mm256_unpacklo_pd(fx, fy), f13 = _mm256_unpackhi_pd(fx, fy);
      const __m128d fij[4] = {_mm256_castpd256_pd128(f02), _mm256_castpd256_pd128(f13),
                              _mm256_extractf128_pd(f02, 1), _mm256_extractf128_pd(f13, 1)};

      // one pair at a time, in the list's order
      for (int k = 0; k < 4; k++) {
        if (!(lanes & (1 << k))) continue;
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
#endif

/* ---------------------------------------------------------------------- */

int PairDMPSPH::pack_reverse_own(int n, int first, double *buf)
{
  const double *drho = DMP::state_drho(atom, state);
  for (int i = 0; i < n; i++) buf[i] = drho[first + i];
  return n;
}

void PairDMPSPH::unpack_reverse_own(int n, int *list_, double *buf)
{
  double *drho = DMP::state_drho(atom, state);
  for (int k = 0; k < n; k++) drho[list_[k]] += buf[k];
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  DMP::write_pair_coeffs(fp, atom->ntypes, setflag, {rho0_ij, c0_ij, mu, cut});
}

void PairDMPSPH::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  DMP::read_pair_coeffs(lmp, fp, atom->ntypes, setflag, {rho0_ij, c0_ij, mu, cut});
}

void PairDMPSPH::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    fprintf(fp, "%d %.17g %.17g %.17g %.17g\n", i, rho0_ij[i][i], c0_ij[i][i], mu[i][i], cut[i][i]);
}

void PairDMPSPH::write_data_all(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      fprintf(fp, "%d %d %.17g %.17g %.17g %.17g\n", i, j, rho0_ij[i][j], c0_ij[i][j], mu[i][j],
              cut[i][j]);
}

/* ----------------------------------------------------------------------
   per-type rest density and sound speed (set by init_one from the I I
   lines, 0 for types without an equation of state) and the per-pair
   support radius: what fix dmp/sph needs for its stability checks
------------------------------------------------------------------------- */

void *PairDMPSPH::extract(const char *str, int &dim)
{
  if (strcmp(str, "rho0") == 0) {
    dim = 1;
    return (void *) rho0;
  }
  if (strcmp(str, "c0") == 0) {
    dim = 1;
    return (void *) c0;
  }
  if (strcmp(str, "cut") == 0) {
    dim = 2;
    return (void *) cut;
  }
  if (strcmp(str, "mu") == 0) {
    dim = 2;
    return (void *) mu;
  }
  return nullptr;
}

double PairDMPSPH::memory_usage()
{
  return Pair::memory_usage() + (double) nmax_packed * MAX_STRIDE * sizeof(double) +
      (double) nmax_prune * (sizeof(int *) + sizeof(int) + 3 * sizeof(double)) +
      (double) nmax_prune_pairs * sizeof(int) + mirror->memory_usage();
}
