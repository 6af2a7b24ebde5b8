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
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { VEST_INIT, VEST_KEEP };
enum { DENSITY_PREDICT, DENSITY_HALFSTEP };

/* ---------------------------------------------------------------------- */

FixDMPSPH::FixDMPSPH(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), stationary(0), vest_mode(VEST_INIT), vest_ready(0),
    density(DENSITY_PREDICT), drho_old(nullptr), dtv(0.0), dtf(0.0)
{
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "stationary") == 0) {
      stationary = 1;
      iarg++;
    } else if (strcmp(arg[iarg], "vest") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "fix {} dmp/sph: keyword 'vest' needs a value, 'init' or 'keep'", id);
      if (strcmp(arg[iarg + 1], "init") == 0)
        vest_mode = VEST_INIT;
      else if (strcmp(arg[iarg + 1], "keep") == 0)
        vest_mode = VEST_KEEP;
      else
        error->all(FLERR, "fix {} dmp/sph: vest value '{}' is not 'init' or 'keep'", id,
                   arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "density") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "fix {} dmp/sph: keyword 'density' needs a value, 'predict' or "
                          "'halfstep'", id);
      if (strcmp(arg[iarg + 1], "predict") == 0)
        density = DENSITY_PREDICT;
      else if (strcmp(arg[iarg + 1], "halfstep") == 0)
        density = DENSITY_HALFSTEP;
      else
        error->all(FLERR, "fix {} dmp/sph: density value '{}' is not 'predict' or 'halfstep'",
                   id, arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR,
                 "fix {} dmp/sph: unknown keyword '{}'; the keywords are 'stationary', "
                 "'vest init|keep' and 'density predict|halfstep'",
                 id, arg[iarg]);
  }

  if (stationary && vest_mode == VEST_KEEP && comm->me == 0)
    error->warning(FLERR, "fix {} dmp/sph: 'vest keep' has no effect with 'stationary' (atoms "
                          "that no moving fix dmp/sph integrates enter with their velocity v)",
                   id);
  // stationary mode moves nothing, so it may share atoms with fix move
  // (a moving wall) without LAMMPS reporting a double integration
  time_integrate = stationary ? 0 : 1;
  restart_global = 1;    // carries vest_ready, so a restart keeps vest bit for bit
  state = DMP::find_sph_state(lmp, "fix dmp/sph");

  // drho_old lives from initial to final integrate, across atom migration
  FixDMPSPH::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
}

FixDMPSPH::~FixDMPSPH()
{
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(drho_old);
}

/* ---------------------------------------------------------------------- */

int FixDMPSPH::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= FINAL_INTEGRATE;
  mask |= PRE_FORCE;    // for setup_pre_force only; pre_force() is the empty default
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixDMPSPH::init()
{
  state = DMP::find_sph_state(lmp, "fix dmp/sph");
  DMP::check_masses(lmp, "fix dmp/sph");
  reset_dt();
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

void FixDMPSPH::initial_integrate(int /*vflag*/)
{
  double *rho = DMP::state_rho(atom, state);
  const double *drho = DMP::state_drho(atom, state);
  const int *mask = atom->mask;
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;

  // density: predicted to t+dt, or LAMMPS's half step
  const double dtrho = (density == DENSITY_PREDICT) ? dtv : dtf;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) {
      drho_old[i] = drho[i];
      rho[i] += dtrho * drho[i];
    }
  if (stationary) return;

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **vest = DMP::state_vest(atom, state);
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int dim = domain->dimension;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    for (int d = 0; d < dim; d++) {
      vest[i][d] = v[i][d] + 2.0 * dtfm * f[i][d];
      v[i][d] += dtfm * f[i][d];
      x[i][d] += dtv * v[i][d];
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixDMPSPH::final_integrate()
{
  double *rho = DMP::state_rho(atom, state);
  const double *drho = DMP::state_drho(atom, state);
  const int *mask = atom->mask;
  int nlocal = atom->nlocal;
  if (igroup == atom->firstgroup) nlocal = atom->nfirst;

  if (density == DENSITY_PREDICT) {
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & groupbit) rho[i] += dtf * (drho[i] - drho_old[i]);
  } else {
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & groupbit) rho[i] += dtf * drho[i];
  }
  if (stationary) return;

  double **v = atom->v;
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int dim = domain->dimension;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    for (int d = 0; d < dim; d++) v[i][d] += dtfm * f[i][d];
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
