/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The pruned neighbour list of pair_style dmp/sph (dmp_sph_prune.h).
------------------------------------------------------------------------- */

#include "dmp_sph_prune.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace DMP;

namespace {
// prune again before any atom has moved more than this fraction of the margin: a pair left
// out was farther than h + delta and is then still farther than h + 0.1 delta
constexpr double PRUNE_MOVE = 0.45;
// two SPH particles closer than this fraction of h (0.1 dx at h = 2.5 dx) have paired: the
// Lucy kernel's gradient vanishes at r = 0, so nothing parts them again (the pairing
// instability of bell-shaped kernels); the prune counts such pairs and warns once per run
constexpr double PAIRED = 0.04;
}    // namespace

SPHPrunedList::SPHPrunedList(LAMMPS *lmp) :
    Pointers(lmp), numneigh(nullptr), firstneigh(nullptr), delta(0.0), pairs(nullptr), x0(nullptr),
    movedsq(0.0), nmax(0), nall(0), nmax_pairs(0), ncalls(-1), paired_warned(0)
{
  for (double &v : stats) v = 0.0;
}

SPHPrunedList::~SPHPrunedList()
{
  memory->sfree(firstneigh);
  memory->destroy(numneigh);
  memory->destroy(pairs);
  memory->destroy(x0);
}

void SPHPrunedList::reset(double delta_)
{
  delta = delta_;
  ncalls = -1;
  for (double &v : stats) v = 0.0;
  paired_warned = 0;
}

bool SPHPrunedList::same_atoms() const
{
  return ncalls == neighbor->ncalls && atom->nlocal + atom->nghost == nall;
}

const double *SPHPrunedList::positions_to_track() const
{
  return (delta > 0.0 && same_atoms()) ? x0 : nullptr;
}

// the ghosts count with their own positions, which the forward communication has brought
// up to date
bool SPHPrunedList::stale() const
{
  if (!same_atoms()) return true;
  const double limsq = PRUNE_MOVE * PRUNE_MOVE * delta * delta;
  return movedsq > limsq;
}

// room for total kept j's and for every atom LAMMPS may hold
void SPHPrunedList::grow(bigint total)
{
  if (total > nmax_pairs) {
    nmax_pairs = total;
    memory->destroy(pairs);
    memory->create(pairs, nmax_pairs, "pair:prune_pairs");
  }
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->sfree(firstneigh);
    memory->destroy(numneigh);
    memory->destroy(x0);
    firstneigh = (int **) memory->smalloc((bigint) nmax * sizeof(int *), "pair:prune_firstneigh");
    memory->create(numneigh, nmax, "pair:prune_numneigh");
    memory->create(x0, (bigint) nmax * 3, "pair:prune_x");
  }
}

void SPHPrunedList::prune(NeighList *list, double **cut, double **core_rc, bool core,
                          const int *has_eos)
{
  const int nall_now = atom->nlocal + atom->nghost;
  const int dim = domain->dimension;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *type = atom->type;
  double **x = atom->x;

  bigint total = 0;
  for (int ii = 0; ii < inum; ii++) total += list->numneigh[ilist[ii]];
  grow(total);

  int *next = pairs;
  // with newton off a pair across two ranks is in both ranks' lists: half a pair each
  const int nlocal = atom->nlocal;
  const bool newton = force->newton_pair;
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
    firstneigh[i] = next;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double rsq = 0.0;
      for (int d = 0; d < dim; d++) rsq += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
      const double h = cut[itype][type[j]];
      const double reach = h + delta;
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
    numneigh[i] = (int) (next - firstneigh[i]);
  }
  stats[3] = paired;
  stats[4] = in_core;
  if (paired > 0.0 && !paired_warned) warn_paired(paired, pi, pj, pr, core);
  for (int i = 0; i < nall_now; i++)
    for (int d = 0; d < dim; d++) x0[(bigint) i * dim + d] = x[i][d];
  nall = nall_now;
  ncalls = neighbor->ncalls;
  stats[0] += 1.0;
  stats[1] = (double) (next - pairs);
  stats[2] = (double) total;
}

// once per run: paired pairs were found (the first, pi and pj at pr, is named)
void SPHPrunedList::warn_paired(double paired, int pi, int pj, double pr, bool core)
{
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
                 core ? "the core is on, so they were pushed together harder than "
                        "it holds: check the time step and the forces"
                      : "pair_style dmp/sph's keyword 'core 0.1' keeps them apart");
}

double SPHPrunedList::memory_usage() const
{
  return (double) nmax * (sizeof(int *) + sizeof(int) + 3 * sizeof(double)) +
      (double) nmax_pairs * sizeof(int);
}
