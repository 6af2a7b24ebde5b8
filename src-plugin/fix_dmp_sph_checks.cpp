/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/sph: its checks of the input and of the run, each stopping
   with an error that names the fix, the bad value and the fix for it.
   At init: no atom integrated twice, only SPH types in a moving fix's
   group, dmp/sph on respa's outer level, and the time step against the
   acoustic and viscous limits of pair dmp/sph, and a warning above the
   density rule's own stable step. At a run's start and every
   'check' steps: positive and finite densities near rho0, finite
   positions and velocities, the time step at the largest speed, and under
   respa with 'inner' no force on an atom outside the inner group.
------------------------------------------------------------------------- */

#include "fix_dmp_sph.h"

#include "dmp_input_checks.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "pair.h"
#include "pair_hybrid.h"
#include "respa.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <string>

using namespace LAMMPS_NS;

// Courant factor of the acoustic time-step rule dt <= CFL_MAX h / (c0 + |v|max), h the
// kernel support radius (Monaghan 1992 with h = the support; doc/fix_dmp_sph.md)
static constexpr double CFL_MAX = 0.25;

// factor of the viscous time-step rule dt <= VISC_MAX h^2 / nu, nu = mu/rho0, h the kernel
// support. Measured here (2D periodic shear flow on a square lattice, dx = 1e-4 m, h = 2.5 dx,
// nu = 1e-6 m^2/s, c0 small enough for the acoustic rule not to bind): stable at 1.6 times
// the decks' 0.125 (h/2)^2/nu = 0.03125 h^2/nu, unstable from 1.7 times; 0.05 is 1.6 times
static constexpr double VISC_MAX = 0.05;

// The largest stable dt c0/h of each density rule for a fluid at rest, with X = nu/(c0 h)
// (doc/fix_dmp_sph.md, "Acoustic stability"): the rule's growth of the kernel-scale sound
// waves per step against what the viscosity takes out. predict gains ~0.26 (omega dt)^4 a
// step, stable below 0.95 X^(1/3) (0.053 at the valve's tiny preset, 0.106 at the paper's
// dx); halfstep ~(omega dt)^2/4, below 2 X; ab2 loses energy up to 0.386 whatever X. The
// lattice analysis of bench/fluid_stability.py gives 0.93-0.97 X^(1/3) and 1.99-2.03 X
// for h = 2-3 dx; the periodic box at dx = 8e-4 m grows as it predicts (16.9 1/s measured
// at 0.1 h/c0 against 16.5, 505 against 499 with halfstep) and, with ab2, runs at 0.25 and
// blows up at 0.3: ab2's limit is the measured 0.25, the acoustic limit CFL_MAX
static constexpr double PREDICT_CFL_COEF = 0.95;
static constexpr double HALFSTEP_CFL_COEF = 2.0;
static constexpr double AB2_CFL = 0.25;

namespace {
// the sub-styles of pair_style hybrid (protected in PairHybrid), through pointers to members
// formed in a derived class
struct HybridStyles : public PairHybrid {
  static int count(PairHybrid *p) { return p->*(&HybridStyles::nstyles); }
  static Pair **list(PairHybrid *p) { return p->*(&HybridStyles::styles); }
};
}    // namespace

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
  nu_ac = 0.0;
  Pair *pair = force->pair_match("dmp/sph", 0);
  if (!pair) return;
  int dim = 0;
  pair_rho0 = (double *) pair->extract("rho0", dim);
  pair_c0 = (double *) pair->extract("c0", dim);
  const double *c0 = pair_c0;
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
      // the density rules' limit: the least viscous pair of the acoustic rule's h/c0
      const double c = std::max(pair_c0[i], pair_c0[j]);
      if (cut[i][j] * c_crit == h_crit * c && (nu_ac == 0.0 || nu < nu_ac)) nu_ac = nu;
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
        "{:.6g} (h = {:.6g}, c0 = {:.6g}, |v|max = {:.6g}); reduce the timestep (the valve deck "
        "takes 0.0625 h/c0, -var cfl, as 0.1 h/c0 grows an instability there; the channel "
        "decks at most 0.125 h/c0); 'dtlimit warn' reports it and goes on",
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
   at a run start: a warning when dt is above the stable step of the
   density rule for the fluid of the pair with the smallest h/c0 (the
   acoustic limit above is Courant's; the rules' own limits lie below it)
------------------------------------------------------------------------- */

double FixDMPSPH::scheme_cfl_limit() const
{
  const double x = nu_ac / (c_crit * h_crit);
  if (density == DENSITY_HALFSTEP) return HALFSTEP_CFL_COEF * x;
  if (density == DENSITY_AB2) return AB2_CFL;
  return PREDICT_CFL_COEF * std::cbrt(x);
}

void FixDMPSPH::check_scheme_limit()
{
  // an inviscid pair (nu_ac 0) gives limit 0: predict and halfstep grow at any step
  if (dtlimit == DTLIMIT_NONE || stationary || !(c_crit > 0.0)) return;
  const double cfl = update->dt * c_crit / h_crit;
  const double limit = scheme_cfl_limit();
  if (cfl <= limit || comm->me != 0) return;
  static const char *names[] = {"predict", "halfstep", "ab2"};
  error->warning(FLERR,
                 "fix {} dmp/sph: timestep {:.6g} is {:.4g} h/c0, above the stable step {:.4g} "
                 "h/c0 of 'density {}' for this fluid (h = {:.6g}, c0 = {:.6g}, nu = {:.6g}): "
                 "sound waves at the kernel scale will grow unless the flow damps them "
                 "(doc/fix_dmp_sph.md, \"Acoustic stability\"); reduce the timestep below "
                 "{:.6g}, or use 'density ab2' (measured stable to {} h/c0)",
                 id, update->dt, cfl, limit, names[density], h_crit, c_crit, nu_ac,
                 limit * h_crit / c_crit, AB2_CFL);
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

/* ----------------------------------------------------------------------
   before the first force call of a run: every atom of the group has a
   positive density (a missing one is 0)
------------------------------------------------------------------------- */

void FixDMPSPH::check_initial_density()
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
