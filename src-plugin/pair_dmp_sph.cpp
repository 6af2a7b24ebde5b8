/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph. The equations (doc/pair_dmp_sph.md):

     f_i    = sum_j [ -m_i m_j (p_i/rho_i^2 + p_j/rho_j^2) F_ij r_ij
                      + 2 mu_ij m_i m_j / (rho_i rho_j) F_ij v_ij ]
     drho_i = sum_j m_j (v_ij . r_ij) F_ij

   with F_ij = (1/r) dW/dr of the Lucy kernel and v_ij built from the
   velocity estimate vest. This file is the style: its keywords, the
   coefficients, init and setup, restart and data files, and compute,
   which prepares the step (pair_dmp_sph_pack.cpp), prunes the list when
   it is stale (dmp_sph_prune.h) and calls the compiled loop its step
   needs from the table of the rank's instruction set (pair_dmp_sph_loop.h,
   pair_dmp_sph_simd.cpp). Where the time goes, and why the loop is shaped
   so: bench/README.md and pair_dmp_sph_loop.h.
------------------------------------------------------------------------- */

#include "pair_dmp_sph.h"

#include "dmp_compat.h"
#include "dmp_input_checks.h"
#include "dmp_pair_restart.h"
#include "dmp_sph_kernel.h"
#include "dmp_sph_records.h"
#include "pair_dmp_sph_loop.h"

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

// the pruned list's margin by default, as a fraction of h: 0.04 h = 0.1 dx at h = 2.5 dx
// keeps about 9 of the 12 pairs per atom a skin of 0.2 h lists, and is pruned again after
// an atom has moved 0.45 of it (about every 45 steps of the paper's channel at 0.1 m/s)
constexpr double PRUNE_DEFAULT = 0.04;

/* ---------------------------------------------------------------------- */

PairDMPSPH::PairDMPSPH(LAMMPS *lmp) : NoSlipPair(lmp, "dmp/sph"), prune(lmp)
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
  simd_request = SIMD_AUTO;
  simd_path = SIMD_BASELINE;
  simd_logged = 0;
  kernels = nullptr;
  packed = nullptr;
  nmax_packed = 0;
  computed = nullptr;
  prune_frac = PRUNE_DEFAULT;
  // compute pair dmp/sph gives the pruned list's statistics
  nextra = 5;
  pvector = prune.stats;
}

/* ---------------------------------------------------------------------- */

PairDMPSPH::~PairDMPSPH()
{
  memory->destroy(packed);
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
  // The default is 'auto', the fastest copy this CPU runs: a user who never reads the
  // performance pages gets the fast loop. Its fused multiply-adds round differently from the
  // baseline copy, which chaotic runs such as the valve amplify into another draw of the same
  // statistics; 'simd baseline' is the bit-for-bit reference across machines and builds
  std::vector<char *> noslip_args;
  simd_request = SIMD_AUTO;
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
                   "pair_style dmp/sph: keyword 'simd' needs a value: 'auto' (the default), "
                   "'baseline', 'avx2' or 'avx512'");
      const char *value = arg[iarg + 1];
      const int request = simd_from_name(value);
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
  double delta = (prune_frac > 0.0 && std::isfinite(hmin)) ? prune_frac * hmin : 0.0;
  if (delta >= neighbor->skin) delta = 0.0;
  prune.reset(delta);
}

/* ---------------------------------------------------------------------- */

void PairDMPSPH::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  prepare_step();
  if (update->setupflag) check_overlaps();
  if (prune.margin() > 0.0 && prune.stale())
    prune.prune(list, cut, core_rc, core_frac > 0.0, has_eos);

  const int newton = force->newton_pair;
  // tally per pair whenever LAMMPS asks for energy/virial: fdotr covers the
  // global virial only, per-atom virials (compute stress/atom) need the tally;
  // the core's copies of the loop only when it is on: without it the loop is what it was
  const int key = DMP::sph_kernel_key(domain->dimension, newton, uniform, noslip == NOSLIP_MIRROR,
                                      evflag, core_frac > 0.0);
  (this->*kernels[key])();

  if (newton) DMP::reverse_comm(comm, this);
  if (vflag_fdotr) virial_fdotr_compute();
}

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
  return Pair::memory_usage() + (double) nmax_packed * DMP::SPH_RECORD_MAX * sizeof(double) +
      prune.memory_usage() + mirror->memory_usage();
}
