/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
------------------------------------------------------------------------- */

#include "dmp_wall_mirror.h"

#include "dmp_compat.h"
#include "dmp_sph_kernel.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"

#include <cmath>
#include <cstring>
#include <utility>

using namespace LAMMPS_NS;
using namespace DMP;

WallMirror::WallMirror(LAMMPS *lmp) :
    Pointers(lmp), uvisc(nullptr), stage(IDLE), stale(1), nmax(0), wallsum(nullptr),
    comm_takes_part(nullptr), comm_fluid_groupbit(0), comm_vest(nullptr)
{
}

WallMirror::~WallMirror()
{
  memory->destroy(uvisc);
  memory->destroy(wallsum);
}

void WallMirror::compute(Pair *pair, NeighList *list, double **support, const int *takes_part,
                         int fluid_groupbit, const SPHStateIndex &state, bool walls_only)
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int dim = domain->dimension;
  const int newton = force->newton_pair;
  const int *mask = atom->mask;
  const int *type = atom->type;
  double **x = atom->x;
  double **v = atom->v;
  double **vest = state_vest(atom, state);

  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(uvisc);
    memory->destroy(wallsum);
    memory->create(uvisc, nmax, 3, "dmp:uvisc");
    memory->create(wallsum, nmax, 4, "dmp:wallsum");
  }

  auto is_wall = [&](int k) {
    return WallMirror::is_wall(type[k], mask[k], takes_part, fluid_groupbit);
  };
  auto is_fluid = [&](int k) {
    return takes_part[type[k]] && (mask[k] & fluid_groupbit);
  };

  // the fluid-wall pairs change only when the list is rebuilt
  if (neighbor->ago == 0 || stale) {
    wallpairs.clear();
    for (int ii = 0; ii < list->inum; ii++) {
      const int i = list->ilist[ii];
      const int *jlist = list->firstneigh[i];
      for (int jj = 0; jj < list->numneigh[i]; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if ((is_wall(i) && is_fluid(j)) || (is_fluid(i) && is_wall(j))) {
          wallpairs.push_back(i);
          wallpairs.push_back(j);
        }
      }
    }
    walls.clear();
    for (int i = 0; i < nlocal; i++)
      if (is_wall(i)) walls.push_back(i);
    stale = 0;
  }

  // the sums of the owned walls and of every ghost (a ghost's goes back to its owner)
  for (const int i : walls) wallsum[i][0] = wallsum[i][1] = wallsum[i][2] = wallsum[i][3] = 0.0;
  for (int i = nlocal; i < nall; i++)
    wallsum[i][0] = wallsum[i][1] = wallsum[i][2] = wallsum[i][3] = 0.0;

  for (size_t k = 0; k < wallpairs.size(); k += 2) {
    int w = wallpairs[k], f = wallpairs[k + 1];
    if (!is_wall(w)) std::swap(w, f);
    if (!newton && w >= nlocal) continue;    // with newton off its owner has the pair too
    double rsq = 0.0;
    for (int d = 0; d < dim; d++) {
      const double del = x[w][d] - x[f][d];
      rsq += del * del;
    }
    const double h = support[type[w]][type[f]];
    if (rsq >= h * h) continue;
    const double wgt = lucy_w(dim, std::sqrt(rsq), h);
    for (int d = 0; d < dim; d++) wallsum[w][d] += wgt * vest[f][d];
    wallsum[w][3] += wgt;
  }
  if (newton) {
    stage = REVERSE;
    DMP::reverse_comm(comm, pair);
  }

  // the walls' mirrored velocities (vest for a wall without fluid within reach); the fluid's
  // rows are vest itself, copied only for a caller that reads every row of uvisc
  if (!walls_only)
    for (int i = 0; i < nlocal; i++)
      for (int d = 0; d < 3; d++) uvisc[i][d] = vest[i][d];
  for (const int i : walls) {
    for (int d = 0; d < 3; d++) uvisc[i][d] = vest[i][d];
    if (wallsum[i][3] > 0.0)
      for (int d = 0; d < dim; d++) uvisc[i][d] = 2.0 * v[i][d] - wallsum[i][d] / wallsum[i][3];
  }
  comm_takes_part = takes_part;
  comm_fluid_groupbit = fluid_groupbit;
  comm_vest = vest;
  stage = FORWARD;
  DMP::forward_comm(comm, pair);
  stage = IDLE;
}

// every ghost gets its owner's velocity of the viscous term: a wall's uvisc, the fluid's vest
int WallMirror::pack_forward(int n, const int *list, double *buf) const
{
  const int *type = atom->type;
  const int *mask = atom->mask;
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    const double *u =
        is_wall(type[j], mask[j], comm_takes_part, comm_fluid_groupbit) ? uvisc[j] : comm_vest[j];
    for (int d = 0; d < 3; d++) buf[m++] = u[d];
  }
  return m;
}

void WallMirror::unpack_forward(int n, int first, const double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int d = 0; d < 3; d++) uvisc[i][d] = buf[m++];
}

int WallMirror::pack_reverse(int n, int first, double *buf) const
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < 4; c++) buf[m++] = wallsum[i][c];
  return m;
}

void WallMirror::unpack_reverse(int n, const int *list, const double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int c = 0; c < 4; c++) wallsum[list[k]][c] += buf[m++];
}

double WallMirror::memory_usage() const
{
  return (double) nmax * 7 * sizeof(double) + (double) wallpairs.capacity() * sizeof(int);
}

/* ---------------------------------------------------------------------- */

NoSlipPair::NoSlipPair(LAMMPS *lmp, const char *name) :
    Pair(lmp), noslip(NOSLIP_PLAIN), style_name(name), vest_groupbit(0), mirror(new WallMirror(lmp))
{
  comm_forward = MAX(RHO_VEST_SIZE, WallMirror::FORWARD_SIZE);
  comm_reverse = WallMirror::REVERSE_SIZE;
}

NoSlipPair::~NoSlipPair()
{
  delete mirror;
}

void NoSlipPair::parse_noslip(int narg, char **arg, bool strict, const char *coeff_hint)
{
  auto mode = [](const char *value) {
    if (strcmp(value, "plain") == 0) return (int) NOSLIP_PLAIN;
    if (strcmp(value, "mirror") == 0) return (int) NOSLIP_MIRROR;
    return -1;
  };
  auto unknown = [&](const char *word) {
    error->all(FLERR, "pair_style {}: {} '{}'; the only keyword is 'noslip plain|mirror' ({})",
               style_name, strict ? "unexpected arguments starting at" : "unknown keyword", word,
               coeff_hint);
  };
  noslip = NOSLIP_PLAIN;
  if (strict && narg != 0 && (narg != 2 || strcmp(arg[0], "noslip") != 0 || mode(arg[1]) < 0))
    unknown(arg[0]);
  for (int iarg = 0; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "noslip") != 0) unknown(arg[iarg]);
    if (iarg + 2 > narg)
      error->all(FLERR, "pair_style {}: keyword 'noslip' needs a value, 'plain' or 'mirror'",
                 style_name);
    const int value = mode(arg[iarg + 1]);
    if (value < 0)
      error->all(FLERR, "pair_style {}: noslip value '{}' is not 'plain' or 'mirror'", style_name,
                 arg[iarg + 1]);
    noslip = value;
  }
}

double **NoSlipPair::viscous_velocities(double **support, const int *takes_part, bool walls_only)
{
  vest_from_v(atom, state, vest_groupbit);
  DMP::forward_comm(comm, this);
  if (noslip != NOSLIP_MIRROR) return state_vest(atom, state);
  mirror->compute(this, list, support, takes_part, vest_groupbit, state, walls_only);
  return mirror->uvisc;
}

int NoSlipPair::pack_forward_comm(int n, int *list_, double *buf, int /*pbc_flag*/, int * /*pbc*/)
{
  if (mirror->comm_active()) return mirror->pack_forward(n, list_, buf);
  return pack_rho_vest(atom, state, n, list_, buf);
}

void NoSlipPair::unpack_forward_comm(int n, int first, double *buf)
{
  if (mirror->comm_active())
    mirror->unpack_forward(n, first, buf);
  else
    unpack_rho_vest(atom, state, n, first, buf);
}

int NoSlipPair::pack_reverse_comm(int n, int first, double *buf)
{
  if (mirror->comm_active()) return mirror->pack_reverse(n, first, buf);
  return pack_reverse_own(n, first, buf);
}

void NoSlipPair::unpack_reverse_comm(int n, int *list_, double *buf)
{
  if (mirror->comm_active())
    mirror->unpack_reverse(n, list_, buf);
  else
    unpack_reverse_own(n, list_, buf);
}

void NoSlipPair::write_restart_settings(FILE *fp)
{
  fwrite(&noslip, sizeof(int), 1, fp);
}

void NoSlipPair::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) utils::sfread(FLERR, &noslip, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&noslip, 1, MPI_INT, 0, world);
}
