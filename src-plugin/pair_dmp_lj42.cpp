/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/lj42. U(r) = 4 eps [(r* / r)^4 - (r* / r)^2], minimum -eps at
   r = sqrt(2) r*, force F(r) = -dU/dr = (8 eps / r) [2 (r* / r)^4 - (r* / r)^2].
   It equals LAMMPS's mie/cut with exponents 4 and 2 (prefactor C = 4),
   written out so the loop needs no pow() and so near-coincident particles
   stop with a named error instead of producing inf/NaN.
------------------------------------------------------------------------- */

#include "pair_dmp_lj42.h"

#include "dmp_pair_restart.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

// Below this fraction of r* two particles are taken to coincide: the 4-2
// force there exceeds 1e12 eps/r* and no time step can resolve it.
static constexpr double COINCIDE = 1.0e-3;

/* ---------------------------------------------------------------------- */

PairDMPLJ42::PairDMPLJ42(LAMMPS *lmp) : Pair(lmp)
{
  writedata = 1;
  restartinfo = 1;
  cut_global = 3.0;
  rc_in_rstar = 1;
  cut_global_given = 0;
  cut = epsilon = rstar = lj1 = lj2 = lj3 = lj4 = offset = nullptr;
}

PairDMPLJ42::~PairDMPLJ42()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(cut);
    memory->destroy(epsilon);
    memory->destroy(rstar);
    memory->destroy(lj1);
    memory->destroy(lj2);
    memory->destroy(lj3);
    memory->destroy(lj4);
    memory->destroy(offset);
  }
}

void PairDMPLJ42::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(cut, n + 1, n + 1, "pair:cut");
  memory->create(epsilon, n + 1, n + 1, "pair:epsilon");
  memory->create(rstar, n + 1, n + 1, "pair:rstar");
  memory->create(lj1, n + 1, n + 1, "pair:lj1");
  memory->create(lj2, n + 1, n + 1, "pair:lj2");
  memory->create(lj3, n + 1, n + 1, "pair:lj3");
  memory->create(lj4, n + 1, n + 1, "pair:lj4");
  memory->create(offset, n + 1, n + 1, "pair:offset");
}

/* ----------------------------------------------------------------------
   pair_style dmp/lj42 [rc] [units rstar|box]
   rc defaults to 3 (in units of r*, the paper's cutoff 3 r*)
------------------------------------------------------------------------- */

void PairDMPLJ42::settings(int narg, char **arg)
{
  cut_global = 3.0;
  rc_in_rstar = 1;
  cut_global_given = 0;
  int iarg = 0;
  if (iarg < narg && strcmp(arg[iarg], "units") != 0) {
    cut_global = utils::numeric(FLERR, arg[iarg], false, lmp);
    cut_global_given = 1;
    iarg++;
  }
  while (iarg < narg) {
    if (strcmp(arg[iarg], "units") == 0 && iarg + 2 <= narg) {
      if (strcmp(arg[iarg + 1], "rstar") == 0)
        rc_in_rstar = 1;
      else if (strcmp(arg[iarg + 1], "box") == 0)
        rc_in_rstar = 0;
      else
        error->all(FLERR, "pair_style dmp/lj42: units '{}' is not 'rstar' or 'box'", arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR,
                 "pair_style dmp/lj42: unexpected argument '{}'; syntax is 'pair_style dmp/lj42 "
                 "[rc] [units rstar|box]'",
                 arg[iarg]);
  }
  if (!(cut_global > 0.0))
    error->all(FLERR, "pair_style dmp/lj42: cutoff {} must be > 0", cut_global);

  // reset cutoffs that were set explicitly
  if (allocated)
    for (int i = 1; i <= atom->ntypes; i++)
      for (int j = i; j <= atom->ntypes; j++)
        if (setflag[i][j]) cut[i][j] = rc_in_rstar ? cut_global * rstar[i][j] : cut_global;
}

/* ----------------------------------------------------------------------
   pair_coeff I J eps rstar [rc]
------------------------------------------------------------------------- */

void PairDMPLJ42::coeff(int narg, char **arg)
{
  if (narg < 4 || narg > 5)
    error->all(FLERR,
               "pair_coeff for dmp/lj42 needs 'I J eps rstar [rc]', got {} values; example: "
               "pair_coeff 2 2 1e-8 1e-4",
               narg);
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  const double eps_one = utils::numeric(FLERR, arg[2], false, lmp);
  const double rstar_one = utils::numeric(FLERR, arg[3], false, lmp);
  if (!(eps_one >= 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/lj42: eps = {} must be >= 0", arg[0], arg[1],
               eps_one);
  if (!(rstar_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/lj42: rstar = {} must be > 0", arg[0], arg[1],
               rstar_one);
  // 'units box' without a global rc would leave the default 3 as a distance (3 m in units si)
  if (!rc_in_rstar && !cut_global_given && narg == 4)
    error->all(FLERR,
               "pair_coeff {} {} for dmp/lj42: no cutoff: with 'units box' the cutoff is a "
               "distance, and none was given (the default 3 would be 3 distance units); give it "
               "on the pair_style line, 'pair_style dmp/lj42 3e-4 units box' (3 r* for r* = "
               "1e-4), or as the 5th value here",
               arg[0], arg[1]);
  double cut_one = rc_in_rstar ? cut_global * rstar_one : cut_global;
  if (narg == 5) {
    const double c = utils::numeric(FLERR, arg[4], false, lmp);
    cut_one = rc_in_rstar ? c * rstar_one : c;
  }
  if (!(cut_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/lj42: cutoff {} must be > 0", arg[0], arg[1],
               cut_one);

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      epsilon[i][j] = eps_one;
      rstar[i][j] = rstar_one;
      cut[i][j] = cut_one;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0)
    error->all(FLERR, "pair_coeff {} {} for dmp/lj42 selects no type pair with I <= J", arg[0],
               arg[1]);
}

/* ----------------------------------------------------------------------
   mixing: LAMMPS's pair_modify mix rule (geometric by default) for eps
   and r*, the cutoff scaled with the mixed r* or mixed like a distance
------------------------------------------------------------------------- */

double PairDMPLJ42::init_one(int i, int j)
{
  if (setflag[i][j] == 0) {
    if (!setflag[i][i] || !setflag[j][j])
      error->all(FLERR,
                 "pair_style dmp/lj42: no pair_coeff for types {} {}, and no 'pair_coeff {} {}' "
                 "and 'pair_coeff {} {}' to mix it from",
                 i, j, i, i, j, j);
    epsilon[i][j] = mix_energy(epsilon[i][i], epsilon[j][j], rstar[i][i], rstar[j][j]);
    rstar[i][j] = mix_distance(rstar[i][i], rstar[j][j]);
    cut[i][j] = rc_in_rstar ? cut_global * rstar[i][j] : mix_distance(cut[i][i], cut[j][j]);
  }
  // below sqrt(2) r*, the minimum of U, the 4-2 force only repels: the attraction that makes
  // the particles stick would be cut away (eps = 0 turns the pair off: any cutoff will do)
  const double rmin = std::sqrt(2.0) * rstar[i][j];
  if (epsilon[i][j] > 0.0 && cut[i][j] < rmin * (1.0 - 1e-12))
    error->all(FLERR,
               "pair_style dmp/lj42: the cutoff of types {} {}, {:.6g} ({:.4g} r*), is below the "
               "minimum of the 4-2 potential at sqrt(2) r* = {:.6g}: within it the force only "
               "repels, so the attraction that makes the particles stick is cut away; give a "
               "cutoff of at least sqrt(10/3) r* = 1.83 r* (the strongest attraction), the "
               "paper's 3 r* ('pair_style dmp/lj42 3.0'){}",
               i, j, cut[i][j], cut[i][j] / rstar[i][j], rmin,
               rc_in_rstar ? ""
                           : "; with 'units box' the cutoff is a distance, not a multiple of r*");
  // far beyond the paper's 3 r* the force is nothing (0.2% of its strongest attraction at
  // 20 r*): such a cutoff is a distance taken for a multiple of r* or the reverse, and would
  // fill the neighbour lists (and the ghost atoms) with pairs that do not interact
  if (epsilon[i][j] > 0.0 && cut[i][j] > 20.0 * rstar[i][j])
    error->all(FLERR,
               "pair_style dmp/lj42: the cutoff of types {} {}, {:.6g} ({:.4g} r*), is above 20 "
               "r*, where the 4-2 force is 0.2% of its strongest attraction: with 'units rstar' "
               "(the default) rc is a multiple of r*, with 'units box' a distance; the paper "
               "uses 3 r*, 'pair_style dmp/lj42 3.0' or 'pair_style dmp/lj42 {:.3g} units box'",
               i, j, cut[i][j], cut[i][j] / rstar[i][j], 3.0 * rstar[i][j]);
  const double rs2 = rstar[i][j] * rstar[i][j];
  lj1[i][j] = 16.0 * epsilon[i][j] * rs2 * rs2;
  lj2[i][j] = 8.0 * epsilon[i][j] * rs2;
  lj3[i][j] = 4.0 * epsilon[i][j] * rs2 * rs2;
  lj4[i][j] = 4.0 * epsilon[i][j] * rs2;
  if (offset_flag) {
    const double r2inv = 1.0 / (cut[i][j] * cut[i][j]);
    offset[i][j] = r2inv * (lj3[i][j] * r2inv - lj4[i][j]);
  } else
    offset[i][j] = 0.0;

  for (double **a : {epsilon, rstar, cut, lj1, lj2, lj3, lj4, offset}) a[j][i] = a[i][j];
  return cut[i][j];
}

/* ---------------------------------------------------------------------- */

void PairDMPLJ42::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  const int newton = force->newton_pair;
  // clang-format off
  if (evflag) {
    if (eflag) { if (newton) eval<1,1,1>(); else eval<1,1,0>(); }
    else       { if (newton) eval<1,0,1>(); else eval<1,0,0>(); }
  } else       { if (newton) eval<0,0,1>(); else eval<0,0,0>(); }
  // clang-format on
  if (vflag_fdotr) virial_fdotr_compute();
}

template <int EVFLAG, int EFLAG, int NEWTON> void PairDMPLJ42::eval()
{
  double **x = atom->x;
  double **f = atom->f;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double *special_lj = force->special_lj;
  double evdwl = 0.0;

  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const int itype = type[i];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      int j = jlist[jj];
      const double factor_lj = special_lj[sbmask(j)];
      j &= NEIGHMASK;
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const int jtype = type[j];
      if (rsq >= cutsq[itype][jtype]) continue;

      if (rsq < COINCIDE * COINCIDE * rstar[itype][jtype] * rstar[itype][jtype])
        error->one(FLERR,
                   "pair_style dmp/lj42: atoms {} and {} are {} apart, below {} r*: the 4-2 "
                   "potential is singular at r = 0; check for overlapping particles in the "
                   "input or reduce the time step",
                   atom->tag[i], atom->tag[j], sqrt(rsq), COINCIDE);

      const double r2inv = 1.0 / rsq;
      const double r4inv = r2inv * r2inv;
      const double fpair =
          factor_lj * r2inv * r4inv * (lj1[itype][jtype] * r2inv - lj2[itype][jtype]) * rsq;
      fxi += delx * fpair;
      fyi += dely * fpair;
      fzi += delz * fpair;
      if (NEWTON || j < nlocal) {
        f[j][0] -= delx * fpair;
        f[j][1] -= dely * fpair;
        f[j][2] -= delz * fpair;
      }
      if (EFLAG)
        evdwl = factor_lj *
            (r2inv * (lj3[itype][jtype] * r2inv - lj4[itype][jtype]) - offset[itype][jtype]);
      if (EVFLAG) ev_tally(i, j, nlocal, NEWTON, evdwl, 0.0, fpair, delx, dely, delz);
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    f[i][2] += fzi;
  }
}

/* ---------------------------------------------------------------------- */

double PairDMPLJ42::single(int /*i*/, int /*j*/, int itype, int jtype, double rsq,
                           double /*factor_coul*/, double factor_lj, double &fforce)
{
  const double r2inv = 1.0 / rsq;
  fforce = factor_lj * r2inv * r2inv * (lj1[itype][jtype] * r2inv - lj2[itype][jtype]);
  return factor_lj *
      (r2inv * (lj3[itype][jtype] * r2inv - lj4[itype][jtype]) - offset[itype][jtype]);
}

/* ---------------------------------------------------------------------- */

void PairDMPLJ42::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  DMP::write_pair_coeffs(fp, atom->ntypes, setflag, {epsilon, rstar, cut});
}

void PairDMPLJ42::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  DMP::read_pair_coeffs(lmp, fp, atom->ntypes, setflag, {epsilon, rstar, cut});
}

void PairDMPLJ42::write_restart_settings(FILE *fp)
{
  fwrite(&cut_global, sizeof(double), 1, fp);
  fwrite(&rc_in_rstar, sizeof(int), 1, fp);
  fwrite(&offset_flag, sizeof(int), 1, fp);
  fwrite(&mix_flag, sizeof(int), 1, fp);
}

void PairDMPLJ42::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &cut_global, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &rc_in_rstar, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &offset_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &mix_flag, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&cut_global, 1, MPI_DOUBLE, 0, world);
  cut_global_given = 1;
  MPI_Bcast(&rc_in_rstar, 1, MPI_INT, 0, world);
  MPI_Bcast(&offset_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&mix_flag, 1, MPI_INT, 0, world);
}

void PairDMPLJ42::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    fprintf(fp, "%d %.17g %.17g\n", i, epsilon[i][i], rstar[i][i]);
}

void PairDMPLJ42::write_data_all(FILE *fp)
{
  // the 5th value is the cutoff as pair_coeff takes it (in r* units by default)
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      fprintf(fp, "%d %d %.17g %.17g %.17g\n", i, j, epsilon[i][j], rstar[i][j],
              rc_in_rstar ? cut[i][j] / rstar[i][j] : cut[i][j]);
}
