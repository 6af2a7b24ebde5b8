/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/sph: the per-step pass before the pair loop, which packs
   every atom's record (dmp_sph_records.h). Pressure p/rho^2 and m/rho are
   per particle, so they are computed here once per particle per step,
   not once per pair; the density check is a flag folded into the same
   pass (the atom is looked for only when the flag says one is bad), which
   also zeroes drho and measures how far the atoms moved since the list was
   pruned.
------------------------------------------------------------------------- */

#include "pair_dmp_sph.h"

#include "dmp_sph_kernel.h"
#include "dmp_sph_records.h"

#include "atom.h"
#include "domain.h"
#include "memory.h"

#include <algorithm>

using namespace LAMMPS_NS;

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
    memory->create(packed, (bigint) nmax_packed * DMP::SPH_RECORD_MAX, "pair:packed");
  }

  // the pruned list's positions, where the atoms are the same as at the prune: the packing
  // pass then also finds how far they have moved since (SPHPrunedList::stale)
  const double *px = prune.positions_to_track();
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
   prune) hands the largest squared displacement since to the pruned list.
   Returns whether every SPH density is positive and finite.
------------------------------------------------------------------------- */

template <int DIM, int MIRROR>
bool PairDMPSPH::pack_records(int nall, double **uvisc, const double *prune_at)
{
  using L = DMP::SPHRecord<DIM, MIRROR>;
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
      all_ok &= DMP::density_ok(r);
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
  prune.record_motion(movedsq);
  return all_ok;
}
