/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/sph. One step of velocity Verlet with the SPH velocity estimate:

     initial:  vest = v + dt f/m         (velocity at t+dt, for the viscous term)
               v   += dt/2 f/m
               x   += dt v
               rho += dt drho            (density at t+dt, predicted)
     final:    v   += dt/2 f/m
               rho += dt/2 (drho_new - drho_old)
                   (so rho(t+dt) = rho(t) + dt/2 (drho_old + drho_new), trapezoidal)

   The forces at t+dt thus see positions AND densities at t+dt. LAMMPS's fix
   sph instead advances rho by dt/2 in each half ("density halfstep", kept
   as an option for porting): its pressure then lags the positions by half
   a step, a delayed restoring force that feeds the acoustic modes. At the
   paper's parameters (c0 = 10 m/s, h = 2.5e-4 m, dt = 1e-6 s) that makes a
   disordered fluid gain energy without any forcing, in LAMMPS's SPH package
   as in this fix in halfstep mode (inputs/validation/periodic_box.in with
   -var density halfstep); the predicted density removes it. In stationary
   mode only the density is advanced, by the same rule.
------------------------------------------------------------------------- */

#include "fix_dmp_sph.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "pair_hybrid.h"
#include "respa.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

// the values of the keywords, in the order of their lists in the constructor
enum { VEST_INIT, VEST_KEEP };
enum { DENSITY_PREDICT, DENSITY_HALFSTEP };
enum { DTLIMIT_ERROR, DTLIMIT_WARN, DTLIMIT_NONE };

// Courant factor of the acoustic time-step rule dt <= CFL_MAX h / (c0 + |v|max), h the
// kernel support radius (Monaghan 1992 with h = the support; doc/fix_dmp_sph.md)
static constexpr double CFL_MAX = 0.25;

// factor of the viscous time-step rule dt <= VISC_MAX h^2 / nu, nu = mu/rho0, h the kernel
// support. Measured here (2D periodic shear flow on a square lattice, dx = 1e-4 m, h = 2.5 dx,
// nu = 1e-6 m^2/s, c0 small enough for the acoustic rule not to bind): stable at 1.6 times
// the decks' 0.125 (h/2)^2/nu = 0.03125 h^2/nu, unstable from 1.7 times; 0.05 is 1.6 times
static constexpr double VISC_MAX = 0.05;

namespace {
// the sub-styles of pair_style hybrid (protected in PairHybrid), through pointers to members
// formed in a derived class
struct HybridStyles : public PairHybrid {
  static int count(PairHybrid *p) { return p->*(&HybridStyles::nstyles); }
  static Pair **list(PairHybrid *p) { return p->*(&HybridStyles::styles); }
};
}    // namespace

/* ---------------------------------------------------------------------- */

FixDMPSPH::FixDMPSPH(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), stationary(0), vest_mode(VEST_INIT), vest_ready(0),
    density(DENSITY_PREDICT), check_every(100), maxdev(0.5), dtlimit(DTLIMIT_ERROR),
    drho_old(nullptr), dtv(0.0), dtf(0.0), pair_rho0(nullptr), h_crit(0.0), c_crit(0.0),
    hv_crit(0.0), nu_crit(0.0), iv_crit(0), jv_crit(0), dt_warned(0), nlevels_respa(0),
    step_respa(nullptr)
{
  body_force = 0;
  fbody[0] = fbody[1] = fbody[2] = 0.0;
  inner_groupbit = 1;    // group all
  inner_group = "all";
  inner_all = 1;
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "stationary") == 0) {
      stationary = 1;
      iarg++;
    } else if (strcmp(arg[iarg], "vest") == 0) {
      vest_mode = keyword_choice(narg, arg, iarg, {"init", "keep"});    // VEST_INIT, _KEEP
      iarg += 2;
    } else if (strcmp(arg[iarg], "density") == 0) {
      density = keyword_choice(narg, arg, iarg, {"predict", "halfstep"});
      iarg += 2;
    } else if (strcmp(arg[iarg], "check") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "fix {} dmp/sph: keyword 'check' needs a step interval N >= 0", id);
      check_every = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (check_every < 0)
        error->all(FLERR,
                   "fix {} dmp/sph: check interval {} must be >= 0 (0 turns the "
                   "stability checks off)",
                   id, check_every);
      iarg += 2;
    } else if (strcmp(arg[iarg], "maxdev") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "fix {} dmp/sph: keyword 'maxdev' needs a value > 0", id);
      maxdev = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(maxdev > 0.0))
        error->all(FLERR,
                   "fix {} dmp/sph: maxdev {} must be > 0 (largest |rho/rho0 - 1| "
                   "tolerated, default 0.5)",
                   id, arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "dtlimit") == 0) {
      dtlimit = keyword_choice(narg, arg, iarg, {"error", "warn", "none"});
      iarg += 2;
    } else if (strcmp(arg[iarg], "force") == 0) {
      if (iarg + 4 > narg)
        error->all(FLERR,
                   "fix {} dmp/sph: keyword 'force' needs three numbers, the force FX FY FZ on "
                   "each atom of the group (as 'fix addforce' takes them; FZ = 0 in 2D)",
                   id);
      for (int d = 0; d < 3; d++) fbody[d] = utils::numeric(FLERR, arg[iarg + 1 + d], false, lmp);
      body_force = 1;
      iarg += 4;
    } else if (strcmp(arg[iarg], "inner") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR,
                   "fix {} dmp/sph: keyword 'inner' needs a group ID: the atoms that feel "
                   "forces on run_style respa's inner levels (e.g. 'inner sticky')",
                   id);
      const int igroup_inner = group->find(arg[iarg + 1]);
      if (igroup_inner < 0)
        error->all(FLERR,
                   "fix {} dmp/sph: inner group '{}' does not exist; define it first (it names "
                   "the atoms that feel forces on respa's inner levels, e.g. 'group sticky "
                   "type 2'), or use 'inner all'",
                   id, arg[iarg + 1]);
      inner_groupbit = group->bitmask[igroup_inner];
      inner_group = arg[iarg + 1];
      iarg += 2;
    } else
      error->all(FLERR,
                 "fix {} dmp/sph: unknown keyword '{}'; the keywords are 'stationary', "
                 "'vest init|keep', 'density predict|halfstep', 'check N', 'maxdev X', "
                 "'dtlimit error|warn|none', 'force FX FY FZ' and 'inner GROUP'",
                 id, arg[iarg]);
  }
  if (body_force && stationary)
    error->all(FLERR,
               "fix {} dmp/sph: keyword 'force' with 'stationary': a stationary fix moves "
               "nothing, so a force on its atoms would do nothing; give the force to the fix "
               "that moves the fluid",
               id);
  if (body_force && domain->dimension == 2 && fbody[2] != 0.0)
    error->all(FLERR,
               "fix {} dmp/sph: force z component {} in a 2D run, where z forces are zeroed; "
               "give 'force {} {} 0'",
               id, fbody[2], fbody[0], fbody[1]);

  if (stationary && vest_mode == VEST_KEEP && comm->me == 0)
    error->warning(FLERR,
                   "fix {} dmp/sph: 'vest keep' has no effect with 'stationary' (atoms "
                   "that no moving fix dmp/sph integrates enter with their velocity v)",
                   id);
  // stationary mode moves nothing, so it may share atoms with fix move
  // (a moving wall) without LAMMPS reporting a double integration; the pair
  // styles read it as "moves its atoms" (DMP::moving_sph_groupbit)
  time_integrate = stationary ? 0 : 1;
  nevery = check_every > 0 ? check_every : 1;    // end_of_step: the stability checks
  restart_global = 1;    // carries vest_ready, so a restart keeps vest bit for bit
  state = DMP::find_sph_state(lmp, "fix dmp/sph");
  // a restart file read before this fix: its dmp/sph entries must come back under their IDs
  restart_ids = DMP::restart_global_ids(lmp, "dmp/sph");

  // drho_old lives from initial to final integrate, across atom migration
  FixDMPSPH::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
}

FixDMPSPH::~FixDMPSPH()
{
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(drho_old);
}

/* ----------------------------------------------------------------------
   keyword with one of a fixed list of values: the value's index (the
   enums above follow the lists' order), or an error naming the keyword,
   the bad value and the choices
------------------------------------------------------------------------- */

int FixDMPSPH::keyword_choice(int narg, char **arg, int iarg,
                              std::initializer_list<const char *> names)
{
  std::string list;
  int k = 0;
  for (const char *n : names) {
    list += fmt::format("{}'{}'", k == 0 ? "" : (k + 1 == (int) names.size() ? " or " : ", "), n);
    k++;
  }
  if (iarg + 2 > narg)
    error->all(FLERR, "fix {} dmp/sph: keyword '{}' needs a value, {}", id, arg[iarg], list);
  k = 0;
  for (const char *n : names) {
    if (strcmp(arg[iarg + 1], n) == 0) return k;
    k++;
  }
  error->all(FLERR, "fix {} dmp/sph: {} value '{}' is not {}", id, arg[iarg], arg[iarg + 1], list);
  return -1;
}

/* ---------------------------------------------------------------------- */

int FixDMPSPH::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= FINAL_INTEGRATE;
  mask |= PRE_FORCE;    // for setup_pre_force only; pre_force() is the empty default
  mask |= INITIAL_INTEGRATE_RESPA;
  mask |= FINAL_INTEGRATE_RESPA;
  mask |= PRE_FORCE_RESPA;    // for setup_pre_force_respa only
  if (check_every > 0) mask |= END_OF_STEP;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixDMPSPH::init()
{
  state = DMP::find_sph_state(lmp, "fix dmp/sph");
  DMP::check_masses(lmp, "fix dmp/sph");
  DMP::check_restart_ids(lmp, this, restart_ids, "whether its velocity estimate is set");
  reset_dt();
  nlevels_respa = 0;
  step_respa = nullptr;
  if (utils::strmatch(update->integrate_style, "^respa")) {
    auto *respa = dynamic_cast<Respa *>(update->integrate);
    nlevels_respa = respa->nlevels;
    step_respa = respa->step;
  }
  // which atoms of the group take the inner levels' kicks: all of them unless 'inner' left
  // some out (then those are kicked on the outer level only)
  bigint left_out = 0;
  if (nlevels_respa > 1) {
    const int *mask = atom->mask;
    for (int i = 0; i < atom->nlocal; i++)
      if ((mask[i] & groupbit) && !(mask[i] & inner_groupbit)) left_out++;
    MPI_Allreduce(MPI_IN_PLACE, &left_out, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  }
  inner_all = (left_out == 0);
  if (body_force && nlevels_respa > 0)
    error->all(FLERR,
               "fix {} dmp/sph: keyword 'force' works with run_style verlet only (under respa "
               "the force belongs on a level); drop it and use 'fix ID {} addforce FX FY FZ' "
               "with 'fix enforce2d' in 2D",
               id, group->names[igroup]);
  find_pair_limits();
  check_integrators();
  check_group_types();
  check_respa_level();
  check_timestep(0.0);
}

/* ----------------------------------------------------------------------
   no atom of the group may be integrated by another fix dmp/sph (its
   density would advance twice), nor, for a moving fix, by any other time
   integrator (fix nve, fix move, ...: both would move it). LAMMPS itself
   only warns about the second; the run then goes on at twice the speed
------------------------------------------------------------------------- */

void FixDMPSPH::check_integrators()
{
  for (int k = 0; k < modify->nfix; k++) {
    Fix *other = modify->fix[k];
    if (other == this) continue;
    auto *sph = dynamic_cast<FixDMPSPH *>(other);
    if (!sph && (stationary || !other->time_integrate)) continue;
    const bigint both = DMP::count_in_all_groups(lmp, groupbit | other->groupbit);
    if (both == 0) continue;
    if (sph) {
      error->all(FLERR,
                 "fix {} dmp/sph: {} atoms of its group '{}' are also in the group '{}' of fix "
                 "{} dmp/sph: their density would be advanced twice per step{}; give every SPH "
                 "particle exactly one fix dmp/sph (e.g. 'group walls subtract all fluid')",
                 id, both, group->names[igroup], group->names[other->igroup], other->id,
                 (!stationary && !sph->is_stationary()) ? ", their positions and velocities too"
                                                        : "");
    } else
      error->all(FLERR,
                 "fix {} dmp/sph: {} atoms of its group '{}' are also integrated by fix {} "
                 "({}, group '{}'): both would move them every step. Give the other fix a group "
                 "without the SPH fluid (e.g. 'group solid subtract all fluid'), or, for SPH "
                 "particles it moves (a wall under fix move), use 'fix ... dmp/sph stationary' "
                 "on them",
                 id, both, group->names[igroup], other->id, other->style,
                 group->names[other->igroup]);
  }
}

/* ----------------------------------------------------------------------
   a moving fix integrates SPH particles: an atom of a type without an
   equation of state in pair_style dmp/sph (a solid) would be moved as
   fluid and taken for fluid by dmp/fsi and the mirror walls
------------------------------------------------------------------------- */

void FixDMPSPH::check_group_types()
{
  if (stationary || !pair_rho0) return;
  const int *mask = atom->mask;
  const int *type = atom->type;
  bigint mine = 0, nbad = 0;
  int first = -1;
  for (int i = 0; i < atom->nlocal; i++)
    if ((mask[i] & groupbit) && !(pair_rho0[type[i]] > 0.0)) {
      if (first < 0) first = i;
      mine++;
    }
  MPI_Allreduce(&mine, &nbad, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (nbad == 0) return;
  // the lowest rank with such an atom names it
  int me = mine ? comm->me : comm->nprocs, owner = 0;
  MPI_Allreduce(&me, &owner, 1, MPI_INT, MPI_MIN, world);
  double info[2] = {0.0, 0.0};
  if (comm->me == owner) {
    info[0] = (double) atom->tag[first];
    info[1] = (double) type[first];
  }
  MPI_Bcast(info, 2, MPI_DOUBLE, owner, world);
  error->all(FLERR,
             "fix {} dmp/sph: {} atoms of its group '{}' (atom {} of type {}, ...) have a type "
             "without an equation of state in pair_style dmp/sph (no 'pair_coeff {} {} rho0 c0 "
             "mu h' line of dmp/sph): fix dmp/sph moves SPH particles, and dmp/fsi would take "
             "these for fluid; move solids with another integrator (LSM bodies: fix nve) and "
             "give fix dmp/sph the fluid group only",
             id, nbad, group->names[igroup], (tagint) info[0], (int) info[1], (int) info[1],
             (int) info[1]);
}

/* ----------------------------------------------------------------------
   run_style respa: dmp/sph on the outermost level, where the density and
   the velocity estimate are advanced
------------------------------------------------------------------------- */

void FixDMPSPH::check_respa_level()
{
  if (nlevels_respa == 0) return;
  auto *respa = dynamic_cast<Respa *>(update->integrate);
  Pair *sph = force->pair_match("dmp/sph", 0);
  if (!respa || !sph) return;
  int level = respa->level_pair;
  auto *hybrid = dynamic_cast<PairHybrid *>(force->pair);
  if (hybrid && respa->nhybrid_styles > 0) {
    Pair **styles = HybridStyles::list(hybrid);
    const int n = std::min(HybridStyles::count(hybrid), respa->nhybrid_styles);
    for (int m = 0; m < n; m++)
      if (styles[m] == sph) level = respa->hybrid_level[m];
  }
  if (level >= 0 && level != nlevels_respa - 1)
    error->all(FLERR,
               "fix {} dmp/sph: run_style respa computes pair_style dmp/sph on level {} of {}, "
               "but it belongs on the outermost level, {}: the density and the velocity "
               "estimate are advanced with the outer step. Put the springs (bonds) on the inner "
               "levels and the pair styles on the outer one, e.g. 'run_style respa 2 4 bond 1 "
               "pair 2' (under pair_style hybrid: 'hybrid' with level {} for dmp/sph)",
               id, level + 1, nlevels_respa, nlevels_respa, nlevels_respa);
}

/* ----------------------------------------------------------------------
   rho0 per type and the smallest h/c0 of pair dmp/sph (none: no checks)
------------------------------------------------------------------------- */

void FixDMPSPH::find_pair_limits()
{
  pair_rho0 = nullptr;
  h_crit = c_crit = 0.0;
  hv_crit = nu_crit = 0.0;
  iv_crit = jv_crit = 0;
  Pair *pair = force->pair_match("dmp/sph", 0);
  if (!pair) return;
  int dim = 0;
  pair_rho0 = (double *) pair->extract("rho0", dim);
  const auto *c0 = (double *) pair->extract("c0", dim);
  auto **cut = (double **) pair->extract("cut", dim);
  if (!pair_rho0 || !c0 || !cut) return;
  const int ntypes = atom->ntypes;
  for (int i = 1; i <= ntypes; i++)
    for (int j = i; j <= ntypes; j++) {
      const double c = std::max(c0[i], c0[j]);
      if (cut[i][j] > 0.0 && c > 0.0 && (c_crit == 0.0 || cut[i][j] / c < h_crit / c_crit)) {
        h_crit = cut[i][j];
        c_crit = c;
      }
    }
  // the viscous rule: nu = mu / rho0 with the smaller rho0 of the two types
  auto **mu = (double **) pair->extract("mu", dim);
  if (!mu) return;
  for (int i = 1; i <= ntypes; i++)
    for (int j = i; j <= ntypes; j++) {
      const double r0 = std::min(pair_rho0[i], pair_rho0[j]);
      if (!(cut[i][j] > 0.0) || !(r0 > 0.0) || !(mu[i][j] > 0.0)) continue;
      const double nu = mu[i][j] / r0;
      if (nu_crit == 0.0 || cut[i][j] * cut[i][j] / nu < hv_crit * hv_crit / nu_crit) {
        hv_crit = cut[i][j];
        nu_crit = nu;
        iv_crit = i;
        jv_crit = j;
      }
    }
}

/* ----------------------------------------------------------------------
   dt against the acoustic limit CFL_MAX h / (c0 + vmax) of the pair with
   the smallest h/c0: above it the explicit scheme is unstable
   (doc/fix_dmp_sph.md, "Stability checks")
------------------------------------------------------------------------- */

void FixDMPSPH::check_timestep(double vmax)
{
  if (dtlimit == DTLIMIT_NONE || stationary) return;
  std::string msg;
  const double limit = (c_crit > 0.0) ? CFL_MAX * h_crit / (c_crit + vmax) : 0.0;
  const double vlimit = (nu_crit > 0.0) ? VISC_MAX * hv_crit * hv_crit / nu_crit : 0.0;
  if (c_crit > 0.0 && update->dt > limit)
    msg = fmt::format(
        "fix {} dmp/sph: timestep {:.6g} is above the acoustic limit {} h/(c0 + |v|max) = "
        "{:.6g} (h = {:.6g}, c0 = {:.6g}, |v|max = {:.6g}); reduce the timestep (the decks use "
        "0.1 h/c0); 'dtlimit warn' reports it and goes on",
        id, update->dt, CFL_MAX, limit, h_crit, c_crit, vmax);
  else if (nu_crit > 0.0 && update->dt > vlimit)
    msg = fmt::format(
        "fix {} dmp/sph: timestep {:.6g} is above the viscous limit {} h^2/nu = {:.6g} of the "
        "dmp/sph pair {} {} (h = {:.6g}, nu = mu/rho0 = {:.6g}), above which the viscous term "
        "is unstable; reduce the timestep (the decks use 0.125 (h/2)^2/nu), or check mu: it "
        "is the dynamic viscosity (Pa s in units si, 0.0035 for blood; 3.5 would be its value "
        "in cP); 'dtlimit warn' reports it and goes on",
        id, update->dt, VISC_MAX, vlimit, iv_crit, jv_crit, hv_crit, nu_crit);
  if (msg.empty()) return;
  if (dtlimit == DTLIMIT_ERROR) error->all(FLERR, msg);
  if (comm->me == 0 && !dt_warned) error->warning(FLERR, msg);
  dt_warned = 1;
}

/* ----------------------------------------------------------------------
   every check_every steps: every integrated atom has finite x, v, rho,
   |rho/rho0 - 1| <= maxdev, and dt obeys the acoustic limit with the
   largest speed; otherwise stop with the atom, its values and the fix,
   before a NaN spreads or atoms are lost
------------------------------------------------------------------------- */

void FixDMPSPH::end_of_step()
{
  check_state(0);
}

/* ----------------------------------------------------------------------
   the checks of end_of_step, also at the start of every run (at_start):
   a density far from rho0 there is a wrong initial state, not yet an
   instability
------------------------------------------------------------------------- */

void FixDMPSPH::check_state(int at_start)
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *rho = DMP::state_rho(atom, state);
  double **x = atom->x;
  double **v = atom->v;

  // worst atom on this rank: badness = |rho/rho0 - 1|, or a huge value when not finite
  struct {
    double value;
    int rank;
  } worst{-1.0, comm->me}, all{};
  int iworst = -1;
  double vmax2 = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double v2 = v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2];
    const double r0 = pair_rho0 ? pair_rho0[type[i]] : 0.0;
    double bad = r0 > 0.0 ? fabs(rho[i] / r0 - 1.0) : 0.0;
    if (!std::isfinite(rho[i]) || !std::isfinite(v2) || !std::isfinite(x[i][0]) ||
        !std::isfinite(x[i][1]) || !std::isfinite(x[i][2]))
      bad = 1e300;
    else if (v2 > vmax2)
      vmax2 = v2;
    if (bad > worst.value) {
      worst.value = bad;
      iworst = i;
    }
  }
  MPI_Allreduce(&worst, &all, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  if (all.value > maxdev) {
    // the rank holding the worst atom tells everyone about it
    double info[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    if (comm->me == all.rank && iworst >= 0) {
      const int i = iworst;
      info[0] = (double) atom->tag[i];
      info[1] = rho[i];
      info[2] = pair_rho0 ? pair_rho0[type[i]] : 0.0;
      info[3] = sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
      info[4] = (double) type[i];
    }
    MPI_Bcast(info, 5, MPI_DOUBLE, all.rank, world);
    const std::string why = (all.value >= 1e300)
        ? std::string("a position, velocity or density that is not finite")
        : fmt::format("|rho/rho0 - 1| = {:.3g} above maxdev {:g}", all.value, maxdev);
    if (at_start)
      error->all(FLERR,
                 "fix {} dmp/sph: at the start of the run (step {}) atom {} (type {}) has density "
                 "{:.6g} (rho0 {:.6g}) and speed {:.6g}: {}. Set the initial density near rho0 "
                 "('set group {} d_rho {:.6g}', or the data file's dmp_sph_state section; rho0 "
                 "and d_rho in the same units), raise 'maxdev' if such a compression is meant, "
                 "or, if an earlier run left it so, reduce the timestep",
                 id, update->ntimestep, (tagint) info[0], (int) info[4], info[1], info[2], info[3],
                 why, group->names[igroup], info[2]);
    error->all(FLERR,
               "fix {} dmp/sph: at step {} atom {} (type {}) has density {:.6g} (rho0 {:.6g}) "
               "and speed {:.6g}: {}. The integration is unstable (timestep {:.6g} too large "
               "for the springs or the fluid, particles overlapping, or a force far above the "
               "scene's); reduce the timestep, check the initial spacing, or raise 'maxdev' if "
               "such a compression is physical",
               id, update->ntimestep, (tagint) info[0], (int) info[4], info[1], info[2], info[3],
               why, update->dt);
  }
  double vmax2_all = 0.0;
  MPI_Allreduce(&vmax2, &vmax2_all, 1, MPI_DOUBLE, MPI_MAX, world);
  check_timestep(sqrt(vmax2_all));
}

void FixDMPSPH::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

/* ----------------------------------------------------------------------
   before the setup force call: check the initial density and, on the
   first run only, start the velocity estimate from v
------------------------------------------------------------------------- */

void FixDMPSPH::setup_pre_force(int /*vflag*/)
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const double *rho = DMP::state_rho(atom, state);

  int bad = 0;
  tagint bad_tag = 0;
  double bad_rho = 0.0;
  for (int i = 0; i < nlocal; i++)
    if ((mask[i] & groupbit) && !(rho[i] > 0.0)) {
      bad = 1;
      bad_tag = atom->tag[i];
      bad_rho = rho[i];
      break;
    }
  int any = 0;
  MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, world);
  if (any) {
    if (bad)
      error->one(FLERR,
                 "fix {} dmp/sph: atom {} has density {}; give every SPH particle its density "
                 "(dmp_sph_state section of the data file, or 'set group {} d_rho <rho0>')",
                 id, bad_tag, bad_rho, group->names[igroup]);
    MPI_Barrier(world);
  }
  // every particle of the group near rho0, finite, and dt within the limits at this speed
  if (check_every > 0) check_state(1);

  if (stationary || vest_ready || vest_mode == VEST_KEEP) {
    vest_ready = 1;
    return;
  }
  double **v = atom->v;
  double **vest = DMP::state_vest(atom, state);
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) {
      vest[i][0] = v[i][0];
      vest[i][1] = v[i][1];
      vest[i][2] = v[i][2];
    }
  vest_ready = 1;
}

/* ---------------------------------------------------------------------- */

// under Verlet the density update rides in the kick's pass over the atoms (one pass instead
// of two, the same operations on each atom: the same run bit for bit); a stationary fix
// advances the density alone
void FixDMPSPH::initial_integrate(int /*vflag*/)
{
  if (stationary)
    density_begin(dtv);
  else
    kick<VEST_SET, 0, KICK_ALL, DENS_BEGIN>(dtf, dtv, 0.0, dtv);
}

void FixDMPSPH::final_integrate()
{
  if (stationary)
    density_end(dtv);
  else if (body_force)
    kick<VEST_NONE, 1, KICK_ALL, DENS_END>(dtf, 0.0, 0.0, dtv);
  else
    kick<VEST_NONE, 0, KICK_ALL, DENS_END>(dtf, 0.0, 0.0, dtv);
}

/* ----------------------------------------------------------------------
   'force FX FY FZ': what 'fix addforce' followed by 'fix enforce2d' do in
   post_force, folded into the loops of this fix. f must hold the force
   from the setup force call on, because the next initial_integrate kicks
   with it; within a step it is added in final_integrate, just before the
   kick reads it. Both add the same numbers to the same forces as the two
   fixes would, so the run is the same bit for bit unless another fix
   changes f in post_force too (then only the order of two additions
   differs: round-off).
------------------------------------------------------------------------- */

void FixDMPSPH::setup(int /*vflag*/)
{
  if (body_force) add_body_force();
}

// what fix addforce and then fix enforce2d do to atom i in post_force
inline void FixDMPSPH::body_force_on(double *fi, double *vi, int dim) const
{
  for (int d = 0; d < 3; d++) fi[d] += fbody[d];
  if (dim == 2) vi[2] = fi[2] = 0.0;
}

void FixDMPSPH::add_body_force()
{
  const int *mask = atom->mask;
  const int dim = domain->dimension;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) body_force_on(atom->f[i], atom->v[i], dim);
}

/* ----------------------------------------------------------------------
   run_style respa: the pair styles (SPH, FSI, LJ 4-2) on the outermost
   level, the springs on the inner ones. Density and vest follow the
   outer step; velocities take every level's kicks and positions drift
   with the innermost step. vest = v + dt f_outer/m at the outer start
   then takes the inner kicks as v does, so when the pairs are computed
   it is the velocity after the inner sub-steps plus the outer half kick
   still to come: with one sub-step it is the Verlet vest exactly.
------------------------------------------------------------------------- */

void FixDMPSPH::setup_pre_force_respa(int vflag, int ilevel)
{
  // once, before the outer level's setup force call (the pairs read vest there)
  if (ilevel == nlevels_respa - 1) setup_pre_force(vflag);
}

void FixDMPSPH::initial_integrate_respa(int /*vflag*/, int ilevel, int /*iloop*/)
{
  const int outer = nlevels_respa - 1;
  if (ilevel == outer) density_begin(step_respa[outer]);
  if (stationary) return;
  const double dthalf = 0.5 * step_respa[ilevel] * force->ftm2v;
  const double dtdrift = (ilevel == 0) ? step_respa[0] : 0.0;
  if (ilevel == outer) {
    // the atoms the inner levels leave out drift the whole outer step now: no inner force
    // changes their velocity until the outer level kicks them again
    if (inner_all)
      kick<VEST_SET>(dthalf, dtdrift);
    else
      kick<VEST_SET, 0, KICK_OUTER_DRIFT>(dthalf, dtdrift, step_respa[outer]);
  } else if (inner_all)
    kick<VEST_ADD>(dthalf, dtdrift);
  else
    kick<VEST_ADD, 0, KICK_INNER_ONLY>(dthalf, dtdrift);
}

void FixDMPSPH::final_integrate_respa(int ilevel, int /*iloop*/)
{
  const int outer = nlevels_respa - 1;
  if (ilevel == outer) density_end(step_respa[outer]);
  if (stationary) return;
  const double dthalf = 0.5 * step_respa[ilevel] * force->ftm2v;
  if (ilevel == outer)
    kick<VEST_NONE>(dthalf, 0.0);
  else if (inner_all)
    kick<VEST_ADD>(dthalf, 0.0);
  else {
    if (check_every > 0 && update->ntimestep % check_every == 0) check_inner_forces(ilevel);
    kick<VEST_ADD, 0, KICK_INNER_ONLY>(dthalf, 0.0);
  }
}

/* ----------------------------------------------------------------------
   on an inner level, after its forces: an atom left out of the inner group
   must feel none of them, or it would miss their kicks without a sign
------------------------------------------------------------------------- */

void FixDMPSPH::check_inner_forces(int ilevel)
{
  double **f = atom->f;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit) || (mask[i] & inner_groupbit)) continue;
    const double fsq = f[i][0] * f[i][0] + f[i][1] * f[i][1] + f[i][2] * f[i][2];
    if (fsq != 0.0)
      error->one(FLERR,
                 "fix {} dmp/sph: atom {} (type {}) is not in the inner group '{}' but feels a "
                 "force of {:.6g} on run_style respa level {} of {}, so it would miss that "
                 "level's kicks; add its atoms to the group (the atoms with bonds or with a "
                 "pair style on an inner level), or drop 'inner'",
                 id, atom->tag[i], atom->type[i], inner_group, std::sqrt(fsq), ilevel + 1,
                 nlevels_respa);
  }
}

/* ----------------------------------------------------------------------
   density over one (outer) step dt: begin stores drho(t) and predicts
   rho(t+dt) (or takes LAMMPS's half step); end corrects with drho(t+dt)
------------------------------------------------------------------------- */

double FixDMPSPH::density_begin_step(double dt) const
{
  return (density == DENSITY_PREDICT) ? dt : 0.5 * dt;
}

inline void FixDMPSPH::density_begin_atom(int i, double *rho, const double *drho, double dtrho)
{
  drho_old[i] = drho[i];
  rho[i] += dtrho * drho[i];
}

inline void FixDMPSPH::density_end_atom(int i, double *rho, const double *drho, double half) const
{
  rho[i] += (density == DENSITY_PREDICT) ? half * (drho[i] - drho_old[i]) : half * drho[i];
}

void FixDMPSPH::density_begin(double dt)
{
  double *rho = DMP::state_rho(atom, state);
  const double *drho = DMP::state_drho(atom, state);
  const int *mask = atom->mask;
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;

  const double dtrho = density_begin_step(dt);
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) density_begin_atom(i, rho, drho, dtrho);
}

void FixDMPSPH::density_end(double dt)
{
  double *rho = DMP::state_rho(atom, state);
  const double *drho = DMP::state_drho(atom, state);
  const int *mask = atom->mask;
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;

  const double half = 0.5 * dt;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) density_end_atom(i, rho, drho, half);
}

/* ----------------------------------------------------------------------
   v += dthalf f/m, then x += dtdrift v (dtdrift 0: no drift); vest is set
   to v + 2 dthalf f/m (the velocity at the end of the step), given the
   same kick, or left alone. With 'inner GROUP' under respa: KICK_INNER_ONLY
   kicks the group's atoms only; KICK_OUTER_DRIFT kicks all and lets those
   outside the group drift dtdrift_out instead of dtdrift. DENS_BEGIN /
   DENS_END: density_begin's / density_end's update of each atom (step
   dtdens) in the same pass
------------------------------------------------------------------------- */

template <int VEST, int BODY, int INNER, int DENS>
void FixDMPSPH::kick(double dthalf, double dtdrift, double dtdrift_out, double dtdens)
{
  static_assert(DENS == DENS_NONE || INNER == KICK_ALL, "the density goes with whole steps");
  if (atom->nlocal == 0) return;    // x, v, f may not be allocated yet
  if (domain->dimension == 2)
    kick_dim<2, VEST, BODY, INNER, DENS>(dthalf, dtdrift, dtdrift_out, dtdens);
  else
    kick_dim<3, VEST, BODY, INNER, DENS>(dthalf, dtdrift, dtdrift_out, dtdens);
}

// The kick's loop, with the dimension known. This pass and its twin in final_integrate were
// a sixth of a channel step through double** rows (every store could alias the row
// pointers, so they were loaded again, and dthalf/m was divided per atom); it now reads the
// per-atom arrays through flat pointers the compiler may take as not aliasing each other
// (LAMMPS's x, v, f and the state's vest are each one contiguous block of 3 doubles per
// atom), with the same arithmetic per atom in the same order: the same run bit for bit
template <int DIM, int VEST, int BODY, int INNER, int DENS>
void FixDMPSPH::kick_dim(double dthalf, double dtdrift, double dtdrift_out, double dtdens)
{
  double *__restrict rho = DMP::state_rho(atom, state);
  const double *__restrict drho = DMP::state_drho(atom, state);
  // density_begin's and density_end's factors
  const double dtrho = density_begin_step(dtdens);
  const double half = 0.5 * dtdens;
  double *__restrict x = atom->x[0];
  double *__restrict v = atom->v[0];
  double *__restrict f = atom->f[0];
  double *__restrict vest = DMP::state_vest(atom, state)[0];
  const double *__restrict rmass = atom->rmass;
  const double *__restrict mass = atom->mass;
  const int *__restrict type = atom->type;
  const int *__restrict mask = atom->mask;
  const int gbit = groupbit, ibit = inner_groupbit;
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;
  // dthalf/m per type, divided once per kick rather than once per atom (the same quotient)
  if (!rmass) {
    dtfm_type.resize(atom->ntypes + 1);
    for (int t = 1; t <= atom->ntypes; t++) dtfm_type[t] = dthalf / mass[t];
  }
  const double *__restrict dtfm_t = dtfm_type.data();

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & gbit)) continue;
    const bool in_inner = (mask[i] & ibit) != 0;
    if (INNER == KICK_INNER_ONLY && !in_inner) continue;
    const double drift = (INNER == KICK_OUTER_DRIFT && !in_inner) ? dtdrift_out : dtdrift;
    if (DENS == DENS_BEGIN)
      density_begin_atom(i, rho, drho, dtrho);
    else if (DENS == DENS_END)
      density_end_atom(i, rho, drho, half);
    const double dtfm = rmass ? dthalf / rmass[i] : dtfm_t[type[i]];
    double *__restrict xi = x + 3 * i;
    double *__restrict vi = v + 3 * i;
    double *__restrict fi = f + 3 * i;
    double *__restrict ui = vest + 3 * i;
    if (BODY) body_force_on(fi, vi, DIM);    // 'force FX FY FZ', just before the kick reads f
    for (int d = 0; d < DIM; d++) {
      if (VEST == VEST_SET) ui[d] = vi[d] + 2.0 * dtfm * fi[d];
      if (VEST == VEST_ADD) ui[d] += dtfm * fi[d];
      vi[d] += dtfm * fi[d];
      if (drift != 0.0) xi[d] += drift * vi[d];
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixDMPSPH::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    const double list[2] = {1.0, (double) vest_ready};
    const int size = sizeof(list);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), 2, fp);
  }
}

void FixDMPSPH::restart(char *buf)
{
  const auto *list = (const double *) buf;
  vest_ready = (int) list[1];
}

/* ----------------------------------------------------------------------
   per-atom drho_old: only meaningful inside a step, so it migrates with
   its atom but needs no restart storage
------------------------------------------------------------------------- */

void FixDMPSPH::grow_arrays(int nmax)
{
  memory->grow(drho_old, nmax, "fix_dmp_sph:drho_old");
}

void FixDMPSPH::copy_arrays(int i, int j, int /*delflag*/)
{
  drho_old[j] = drho_old[i];
}

int FixDMPSPH::pack_exchange(int i, double *buf)
{
  buf[0] = drho_old[i];
  return 1;
}

int FixDMPSPH::unpack_exchange(int nlocal, double *buf)
{
  drho_old[nlocal] = buf[0];
  return 1;
}

double FixDMPSPH::memory_usage()
{
  return (double) atom->nmax * sizeof(double);
}
