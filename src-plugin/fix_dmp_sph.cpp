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

   density ab2 (Adams-Bashforth-Moulton of order 2) predicts with the rate of
   the step before too and corrects from rho(t), not from the prediction:

     initial:  rho += dt (3/2 drho - 1/2 drho_prev)
               drho_corr = 2 drho - drho_prev
     final:    rho += dt/2 (drho_new - drho_corr)
                   (so again rho(t+dt) = rho(t) + dt/2 (drho + drho_new))

   drho_corr undoes the predictor's extra dt/2 (drho - drho_prev); kept in
   the density instead, it is a first-order error that damps sound waves at
   a rate proportional to dt (doc/fix_dmp_sph.md, "The corrector, mended").
------------------------------------------------------------------------- */

#include "fix_dmp_sph.h"

#include "dmp_input_checks.h"
#include "dmp_restart_checks.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "respa.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixDMPSPH::FixDMPSPH(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), stationary(0), vest_mode(VEST_INIT), vest_ready(0),
    density(DENSITY_PREDICT), check_every(100), maxdev(0.5), dtlimit(DTLIMIT_ERROR),
    drho_old(nullptr), drho_corr(nullptr), nmax_old(0), dtv(0.0), dtf(0.0), pair_rho0(nullptr),
    pair_c0(nullptr), h_crit(0.0), c_crit(0.0), hv_crit(0.0), nu_crit(0.0), nu_ac(0.0), iv_crit(0),
    jv_crit(0), dt_warned(0), nlevels_respa(0), step_respa(nullptr)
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
      density = keyword_choice(narg, arg, iarg, {"predict", "halfstep", "ab2"});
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
                 "'vest init|keep', 'density predict|halfstep|ab2', 'check N', 'maxdev X', "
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

  // drho_old lives from initial to final integrate, across atom migration (with ab2 from
  // step to step, and in restart files)
  FixDMPSPH::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  // drho_old travels with a migrating atom, and with ab2 drho_corr (read only by ab2)
  maxexchange = (density == DENSITY_AB2) ? 2 : 1;
  if (density == DENSITY_AB2) {
    restart_peratom = 1;
    atom->add_callback(Atom::RESTART);
  }
}

FixDMPSPH::~FixDMPSPH()
{
  atom->delete_callback(id, Atom::GROW);
  if (restart_peratom) atom->delete_callback(id, Atom::RESTART);
  memory->destroy(drho_old);
  memory->destroy(drho_corr);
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
  check_scheme_limit();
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
  check_initial_density();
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
  if (density == DENSITY_AB2) start_ab2_history();
}

/* ----------------------------------------------------------------------
   density ab2: an atom without a rate of the step before (a new fix, an
   atom created since, a restart file without this fix's values) takes the
   rate of the setup force call, so its first step predicts as 'predict'
   does; the others keep theirs, so a run continued from a restart file is
   the run split there, bit for bit
------------------------------------------------------------------------- */

void FixDMPSPH::start_ab2_history()
{
  const double *drho = DMP::state_drho(atom, state);
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if ((mask[i] & groupbit) && std::isnan(drho_old[i])) drho_old[i] = drho[i];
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
   density over one (outer) step dt: begin stores drho(t) and predicts
   rho(t+dt) (or takes LAMMPS's half step); end corrects with drho(t+dt)
------------------------------------------------------------------------- */

double FixDMPSPH::density_begin_step(double dt) const
{
  return (density == DENSITY_HALFSTEP) ? 0.5 * dt : dt;
}

inline void FixDMPSPH::density_begin_atom(int i, double *rho, const double *drho, double dtrho)
{
  if (density == DENSITY_AB2) {
    // drho_old still holds the rate of the step before (Adams-Bashforth's predictor); the
    // corrector must take the prediction's lead back out: drho_corr = 2 drho - drho_prev
    rho[i] += dtrho * (1.5 * drho[i] - 0.5 * drho_old[i]);
    drho_corr[i] = 2.0 * drho[i] - drho_old[i];
  } else
    rho[i] += dtrho * drho[i];
  drho_old[i] = drho[i];
}

inline void FixDMPSPH::density_end_atom(int i, double *rho, const double *drho, double half) const
{
  if (density == DENSITY_HALFSTEP)
    rho[i] += half * drho[i];
  else
    rho[i] += half * (drho[i] - (density == DENSITY_AB2 ? drho_corr[i] : drho_old[i]));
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
   per-atom drho_old: the rate at the start of the step, for the corrector
   (from initial to final integrate) and, with ab2, for the next step's
   predictor; drho_corr: ab2's corrector rate, from initial to final
   integrate. Both migrate with their atom. New slots hold NaN, "no
   history", which start_ab2_history fills at the next run start
------------------------------------------------------------------------- */

void FixDMPSPH::grow_arrays(int nmax)
{
  memory->grow(drho_old, nmax, "fix_dmp_sph:drho_old");
  memory->grow(drho_corr, nmax, "fix_dmp_sph:drho_corr");
  for (int i = nmax_old; i < nmax; i++)
    drho_old[i] = drho_corr[i] = std::numeric_limits<double>::quiet_NaN();
  nmax_old = nmax;
}

/* ----------------------------------------------------------------------
   density ab2: drho_old in restart files (restart_peratom), so that a run
   continued from one predicts its first step as the uninterrupted run does
------------------------------------------------------------------------- */

int FixDMPSPH::pack_restart(int i, double *buf)
{
  buf[0] = 2;    // this fix's count, read by the fixes that unpack before it
  buf[1] = drho_old[i];
  return 2;
}

void FixDMPSPH::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  drho_old[nlocal] = extra[nlocal][m + 1];
}

int FixDMPSPH::maxsize_restart()
{
  return 2;
}

int FixDMPSPH::size_restart(int /*nlocal*/)
{
  return 2;
}

void FixDMPSPH::copy_arrays(int i, int j, int /*delflag*/)
{
  drho_old[j] = drho_old[i];
  drho_corr[j] = drho_corr[i];
}

int FixDMPSPH::pack_exchange(int i, double *buf)
{
  buf[0] = drho_old[i];
  if (density != DENSITY_AB2) return 1;
  buf[1] = drho_corr[i];
  return 2;
}

int FixDMPSPH::unpack_exchange(int nlocal, double *buf)
{
  drho_old[nlocal] = buf[0];
  if (density != DENSITY_AB2) return 1;
  drho_corr[nlocal] = buf[1];
  return 2;
}

double FixDMPSPH::memory_usage()
{
  return 2.0 * atom->nmax * sizeof(double);
}
