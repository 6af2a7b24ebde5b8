/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: the checks of its input, each stopping with an
   error that names the command, the bad value and the fix: the kernel
   support against the particle spacing the masses give, the core's
   radius, pairs removed by pair_style hybrid or neigh_modify exclude, the
   neighbour skin, duplicated particles at a run's start, and a density
   that is not positive and finite. Off the step loop, except the last,
   which the packing pass only flags.
------------------------------------------------------------------------- */

#include "pair_dmp_sph.h"

#include "dmp_input_checks.h"
#include "dmp_sph_records.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "neigh_list.h"
#include "neighbor.h"

#include <algorithm>
#include <cmath>
#include <limits>

using namespace LAMMPS_NS;

// a core must leave particles at their rest spacing untouched: its radius stays below this
// fraction of the spacing the mass and rho0 give (the valve's 0.25 dx is well inside)
constexpr double CORE_MAX_SPACING = 0.8;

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

constexpr double H_MIN_SPACINGS = 1.2;
constexpr double H_MAX_SPACINGS = 10.0;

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
   the first SPH atom (owned or ghost) with a density that is not positive
   and finite, named in the error; only called when prepare_step found one
------------------------------------------------------------------------- */

void PairDMPSPH::report_bad_density()
{
  const double *rho = DMP::state_rho(atom, state);
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) {
    const int t = atom->type[i];
    if (has_eos[t] && !DMP::density_ok(rho[i]))
      error->one(FLERR,
                 "pair_style dmp/sph: atom {} (type {}) has density {}; set the initial density "
                 "(dmp_sph_state section of the data file or 'set ... d_rho'), or reduce the "
                 "time step if it was valid before",
                 atom->tag[i], t, rho[i]);
  }
  error->one(FLERR, "pair_style dmp/sph: a density check failed, but no atom has a bad density");
}

/* ----------------------------------------------------------------------
   at the setup of a run: two SPH particles closer than OVERLAP h are the
   same particle twice (a duplicated lattice or data line). Their kernel
   gradient vanishes, so nothing would push them apart and the run would
   carry twice the mass at one point without a sign; stop instead.
------------------------------------------------------------------------- */

constexpr double OVERLAP = 1e-3;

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
