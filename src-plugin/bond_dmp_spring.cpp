/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   bond_style dmp/spring
   bond_coeff T K r0 gamma

   A harmonic spring with a dashpot beside it (a Kelvin-Voigt element),
   for each bond i-j with del = x_i - x_j, r = |del|, e = del/r:

     E   = K (r - r0)^2                           (bond_style harmonic's)
     F_i = -2 K (r - r0) e - gamma ((v_i - v_j) . e) e,    F_j = -F_i

   The dashpot acts on the rate of stretch alone: a rigid translation or
   rotation of the pair (v_i - v_j perpendicular to e) feels nothing, so it
   damps a body's springs without resisting its motion through the fluid,
   and it is Galilean-invariant. It has no potential: the energy tallied is
   the spring's; the virial is that of the whole pair force, as LAMMPS's
   ev_tally() makes it from the scalar F/r. With gamma = 0 the forces are
   bond_style harmonic's, operation for operation, so one style serves
   damped and undamped bodies alike. Doc: doc/bond_dmp_spring.md
------------------------------------------------------------------------- */

#include "bond_dmp_spring.h"

#include "atom.h"
#include "bond_hybrid.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

BondDMPSpring::BondDMPSpring(LAMMPS *lmp) :
    Bond(lmp), k(nullptr), r0(nullptr), gamma(nullptr), tap(nullptr)
{
  // fix adapt may change K, r0 and gamma (extract())
  reinitflag = 1;
  writedata = 1;
}

BondDMPSpring::~BondDMPSpring()
{
  if (allocated && !copymode) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(gamma);
  }
}

/* ---------------------------------------------------------------------- */

void BondDMPSpring::compute(int eflag, int vflag)
{
  double ebond = 0.0;
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  double **extra = tap;

  for (int n = 0; n < nbondlist; n++) {
    const int i1 = bondlist[n][0];
    const int i2 = bondlist[n][1];
    const int type = bondlist[n][2];

    const double delx = x[i1][0] - x[i2][0];
    const double dely = x[i1][1] - x[i2][1];
    const double delz = x[i1][2] - x[i2][2];

    // the spring in bond_style harmonic's operations and order: gamma = 0 is that style
    // bit for bit
    const double rsq = delx * delx + dely * dely + delz * delz;
    const double r = sqrt(rsq);
    const double dr = r - r0[type];
    const double rk = k[type] * dr;
    double fbond = (r > 0.0) ? -2.0 * rk / r : 0.0;
    if (eflag) ebond = rk * dr;

    // the dashpot, -gamma (dv . e) e = -gamma (dv . del) / r^2 del: the same scalar times
    // del as the spring, so forces and virial take the whole pair force at once
    if (gamma[type] > 0.0 && r > 0.0) {
      const double dvdel = delx * (v[i1][0] - v[i2][0]) + dely * (v[i1][1] - v[i2][1]) +
          delz * (v[i1][2] - v[i2][2]);
      fbond -= gamma[type] * dvdel / rsq;
    }

    if (newton_bond || i1 < nlocal) {
      f[i1][0] += delx * fbond;
      f[i1][1] += dely * fbond;
      f[i1][2] += delz * fbond;
      if (extra) {
        extra[i1][0] += delx * fbond;
        extra[i1][1] += dely * fbond;
        extra[i1][2] += delz * fbond;
      }
    }
    if (newton_bond || i2 < nlocal) {
      f[i2][0] -= delx * fbond;
      f[i2][1] -= dely * fbond;
      f[i2][2] -= delz * fbond;
      if (extra) {
        extra[i2][0] -= delx * fbond;
        extra[i2][1] -= dely * fbond;
        extra[i2][2] -= delz * fbond;
      }
    }

    if (evflag) ev_tally(i1, i2, nlocal, newton_bond, ebond, fbond, delx, dely, delz);
  }
}

/* ---------------------------------------------------------------------- */

void BondDMPSpring::allocate()
{
  allocated = 1;
  const int n = atom->nbondtypes;
  memory->create(k, n + 1, "dmp/spring:k");
  memory->create(r0, n + 1, "dmp/spring:r0");
  memory->create(gamma, n + 1, "dmp/spring:gamma");
  memory->create(setflag, n + 1, "dmp/spring:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

/* ----------------------------------------------------------------------
   the style takes no arguments (LAMMPS 2021's Bond::settings() would
   accept any silently)
------------------------------------------------------------------------- */

void BondDMPSpring::settings(int narg, char **arg)
{
  if (narg > 0)
    error->all(FLERR,
               "bond_style dmp/spring takes no arguments, got '{}'; its coefficients go in "
               "'bond_coeff T K r0 gamma'",
               arg[0]);
}

/* ----------------------------------------------------------------------
   one coefficient: a finite number >= 0, or an error naming the bond
   type, the coefficient and its meaning
------------------------------------------------------------------------- */

double BondDMPSpring::parse_coeff(const char *value, const char *what, const char *name,
                                  const char *rule, const char *type) const
{
  if (!utils::is_double(value))
    error->all(FLERR,
               "bond_coeff {} for dmp/spring: {} {} = '{}' is not a number; the coefficients "
               "are 'T K r0 gamma' ({})",
               type, what, name, value, rule);
  const double x = utils::numeric(FLERR, value, false, lmp);
  if (!std::isfinite(x))
    error->all(FLERR, "bond_coeff {} for dmp/spring: {} {} = {} is out of range ({})", type, what,
               name, value, rule);
  if (x < 0.0)
    error->all(FLERR, "bond_coeff {} for dmp/spring: {} {} = {} must be >= 0 ({})", type, what,
               name, value, rule);
  return x;
}

/* ---------------------------------------------------------------------- */

void BondDMPSpring::coeff(int narg, char **arg)
{
  if (narg != 4)
    error->all(FLERR,
               "bond_coeff for dmp/spring needs 4 values 'T K r0 gamma', got {} (T: bond type, "
               "K: spring constant of E = K (r - r0)^2, r0: rest length, gamma: dashpot, force "
               "per velocity, 0 for none)",
               narg);
  if (!allocated) allocate();

  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);

  const double k_one = parse_coeff(arg[1], "spring constant", "K",
                                   "E = K (r - r0)^2, energy per distance^2", arg[0]);
  const double r0_one = parse_coeff(arg[2], "rest length", "r0", "a distance", arg[0]);
  const double gamma_one = parse_coeff(
      arg[3], "dashpot", "gamma",
      "force per relative velocity along the bond, e.g. kg/s in units si; 0: no dashpot", arg[0]);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    k[i] = k_one;
    r0[i] = r0_one;
    gamma[i] = gamma_one;
    setflag[i] = 1;
    count++;
  }
  if (count == 0)
    error->all(FLERR, "bond_coeff {} for dmp/spring: the range holds no bond type (1 to {})",
               arg[0], atom->nbondtypes);
}

/* ----------------------------------------------------------------------
   the dashpot reads the velocities of the bonded atoms, ghosts included:
   LAMMPS sends those only with 'comm_modify vel yes'. Without it, a ghost's
   velocity is whatever it held when it was made a ghost, and the result
   would depend on the domain decomposition
------------------------------------------------------------------------- */

void BondDMPSpring::init_style()
{
  if (comm->ghost_velocity) return;
  for (int i = 1; i <= atom->nbondtypes; i++)
    if (gamma[i] > 0.0)
      error->all(FLERR,
                 "bond_style dmp/spring: bond type {} has a dashpot (gamma = {}), which reads the "
                 "velocities of ghost atoms, and they are not communicated; add 'comm_modify "
                 "vel yes' to the input before this command",
                 i, gamma[i]);
}

/* ---------------------------------------------------------------------- */

bool BondDMPSpring::damped() const
{
  if (!allocated) return false;
  for (int i = 1; i <= atom->nbondtypes; i++)
    if (gamma[i] > 0.0) return true;
  return false;
}

bool BondDMPSpring::reads_velocities(Bond *bond)
{
  if (auto *spring = dynamic_cast<BondDMPSpring *>(bond)) return spring->damped();
  if (auto *hybrid = dynamic_cast<BondHybrid *>(bond))
    for (int m = 0; m < hybrid->nstyles; m++)
      if (reads_velocities(hybrid->styles[m])) return true;
  return false;
}

/* ---------------------------------------------------------------------- */

double BondDMPSpring::equilibrium_distance(int i)
{
  return r0[i];
}

/* ---------------------------------------------------------------------- */

void BondDMPSpring::write_restart(FILE *fp)
{
  fwrite(&k[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&r0[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&gamma[1], sizeof(double), atom->nbondtypes, fp);
}

void BondDMPSpring::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nbondtypes;
  if (comm->me == 0) {
    utils::sfread(FLERR, &k[1], sizeof(double), n, fp, nullptr, error);
    utils::sfread(FLERR, &r0[1], sizeof(double), n, fp, nullptr, error);
    utils::sfread(FLERR, &gamma[1], sizeof(double), n, fp, nullptr, error);
  }
  MPI_Bcast(&k[1], n, MPI_DOUBLE, 0, world);
  MPI_Bcast(&r0[1], n, MPI_DOUBLE, 0, world);
  MPI_Bcast(&gamma[1], n, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

/* ----------------------------------------------------------------------
   the Bond Coeffs section: shortest decimals that read back to the same
   doubles (bond_style harmonic's %g keeps 6 digits)
------------------------------------------------------------------------- */

void BondDMPSpring::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nbondtypes; i++)
    fputs(fmt::format("{} {} {} {}\n", i, k[i], r0[i], gamma[i]).c_str(), fp);
}

/* ----------------------------------------------------------------------
   the spring's energy and force alone: single() is given no velocities
   (bond_write calls it with atom types for i and j), so the dashpot's
   share is not in it
------------------------------------------------------------------------- */

double BondDMPSpring::single(int type, double rsq, int /*i*/, int /*j*/, double &fforce)
{
  const double r = sqrt(rsq);
  const double dr = r - r0[type];
  const double rk = k[type] * dr;
  fforce = (r > 0.0) ? -2.0 * rk / r : 0.0;
  return rk * dr;
}

/* ----------------------------------------------------------------------
   the per-type coefficients for fix adapt (kappa and r0 as bond_style
   harmonic names them)
------------------------------------------------------------------------- */

void *BondDMPSpring::extract(const char *str, int &dim)
{
  dim = 1;
  if (strcmp(str, "kappa") == 0) return (void *) k;
  if (strcmp(str, "r0") == 0) return (void *) r0;
  if (strcmp(str, "gamma") == 0) return (void *) gamma;
  return nullptr;
}
