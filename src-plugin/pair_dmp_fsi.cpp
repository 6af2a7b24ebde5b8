/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   pair_style dmp/fsi. For a fluid particle i and a solid particle j:

     f_i = K [12 (r* / r)^12 - 6 (r* / r)^6] / r^2 r_ij     for r < 2^(1/6) r*
         + 2 mu m_i m_j / (rho_i rho_j) F_ij v_ij      for r < h

   F_ij = (1/r) dW/dr of the Lucy kernel of support h; v_ij uses the
   fluid's velocity estimate and the solid's own velocity v (vest = v for
   every atom no moving fix dmp/sph integrates), so the no-slip force sees
   the solid where it really is going. Forces are equal and opposite, so
   momentum passes between fluid and solid and is not lost. The energy is
   the repulsion shifted by K/4 to vanish at its cutoff (WCA form); the
   viscous force is dissipative and has none. With "noslip mirror" the
   solid enters the viscous term with its mirrored velocity (see
   dmp_wall_mirror.h), as SPH walls do in dmp/sph.
------------------------------------------------------------------------- */

#include "pair_dmp_fsi.h"

#include "dmp_input_checks.h"
#include "dmp_pair_restart.h"
#include "dmp_sph_kernel.h"
#include "dmp_wall_mirror.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"

#include <cmath>

using namespace LAMMPS_NS;

static const double TWO_1_6 = 1.122462048309373;    // 2^(1/6)
static constexpr double COINCIDE = 1.0e-3;

/* ---------------------------------------------------------------------- */

PairDMPFSI::PairDMPFSI(LAMMPS *lmp) : NoSlipPair(lmp, "dmp/fsi")
{
  restartinfo = 1;
  // coefficients exist for cross pairs only (fluid-solid), which the
  // per-type Pair Coeffs section of a data file cannot hold: not written
  writedata = 0;
  kwall = rstar = mu = hvisc = rcrep_sq = gradfac = cut = nullptr;
  rstar_sq = coincide_sq = visc_sq = twomu = nullptr;
  takes_part = nullptr;
  computed = nullptr;
}

PairDMPFSI::~PairDMPFSI()
{
  if (allocated) {
    memory->destroy(takes_part);
    memory->destroy(computed);
    memory->destroy(setflag);
    memory->destroy(cutsq);
    for (double **a :
         {kwall, rstar, mu, hvisc, rcrep_sq, gradfac, cut, rstar_sq, coincide_sq, visc_sq, twomu})
      memory->destroy(a);
  }
}

void PairDMPFSI::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(kwall, n + 1, n + 1, "pair:kwall");
  memory->create(rstar, n + 1, n + 1, "pair:rstar");
  memory->create(mu, n + 1, n + 1, "pair:mu");
  memory->create(hvisc, n + 1, n + 1, "pair:hvisc");
  memory->create(rcrep_sq, n + 1, n + 1, "pair:rcrep_sq");
  memory->create(gradfac, n + 1, n + 1, "pair:gradfac");
  memory->create(cut, n + 1, n + 1, "pair:cut");
  memory->create(rstar_sq, n + 1, n + 1, "pair:rstar_sq");
  memory->create(coincide_sq, n + 1, n + 1, "pair:coincide_sq");
  memory->create(visc_sq, n + 1, n + 1, "pair:visc_sq");
  memory->create(twomu, n + 1, n + 1, "pair:twomu");
  memory->create(takes_part, n + 1, "pair:takes_part");
  memory->create(computed, n + 1, n + 1, "pair:computed");
  for (int i = 0; i <= n; i++)
    for (int j = 0; j <= n; j++) computed[i][j] = 0;
}

void PairDMPFSI::settings(int narg, char **arg)
{
  parse_noslip(narg, arg, true, "the coefficients go in 'pair_coeff I J K rstar mu h'");
}

/* ----------------------------------------------------------------------
   pair_coeff I J K rstar mu h
------------------------------------------------------------------------- */

void PairDMPFSI::coeff(int narg, char **arg)
{
  if (narg != 6)
    error->all(FLERR,
               "pair_coeff for dmp/fsi needs 6 values 'I J K rstar mu h', got {}; example (the "
               "paper): pair_coeff 1 3 1e-4 1e-4 0.0035 2.5e-4",
               narg);
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  const double k_one = utils::numeric(FLERR, arg[2], false, lmp);
  const double rs_one = utils::numeric(FLERR, arg[3], false, lmp);
  const double mu_one = utils::numeric(FLERR, arg[4], false, lmp);
  const double h_one = utils::numeric(FLERR, arg[5], false, lmp);
  if (!(k_one >= 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/fsi: repulsion strength K = {} must be >= 0",
               arg[0], arg[1], k_one);
  if (!(rs_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/fsi: rstar = {} must be > 0", arg[0], arg[1],
               rs_one);
  if (!(mu_one >= 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/fsi: viscosity mu = {} must be >= 0", arg[0],
               arg[1], mu_one);
  if (!(h_one > 0.0))
    error->all(FLERR, "pair_coeff {} {} for dmp/fsi: kernel support h = {} must be > 0", arg[0],
               arg[1], h_one);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      kwall[i][j] = k_one;
      rstar[i][j] = rs_one;
      mu[i][j] = mu_one;
      hvisc[i][j] = h_one;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0)
    error->all(FLERR, "pair_coeff {} {} for dmp/fsi selects no type pair with I <= J", arg[0],
               arg[1]);
}

void PairDMPFSI::init_style()
{
  state = DMP::find_sph_state(lmp, "pair_style dmp/fsi");
  DMP::check_masses(lmp, "pair_style dmp/fsi");
  vest_groupbit = DMP::moving_sph_groupbit(lmp);
  // the viscous term is computed in mass*distance/time^2 (the repulsion, from the energy K,
  // is in LAMMPS's force unit in any unit style)
  bool viscous = false;
  for (int t = 1; t <= atom->ntypes; t++) {
    takes_part[t] = 0;
    for (int u = 1; u <= atom->ntypes; u++)
      if (setflag[MIN(t, u)][MAX(t, u)]) {
        takes_part[t] = 1;
        if (mu[MIN(t, u)][MAX(t, u)] > 0.0) viscous = true;
      }
  }
  if (viscous) DMP::check_force_units(lmp, "pair_style dmp/fsi (its viscous no-slip term)");
  for (int i = 0; i <= atom->ntypes; i++)
    for (int j = 0; j <= atom->ntypes; j++) computed[i][j] = 0;
  mirror->invalidate();
  neighbor->request(this, instance_me);
}

double PairDMPFSI::init_one(int i, int j)
{
  if (!setflag[i][j])
    error->all(FLERR,
               "pair_style dmp/fsi: no pair_coeff for types {} {}; add 'pair_coeff {} {} K rstar "
               "mu h' (there is no mixing for fluid-structure coefficients)",
               i, j, i, j);
  const double rc = TWO_1_6 * rstar[i][j];
  rcrep_sq[i][j] = rc * rc;
  gradfac[i][j] = DMP::lucy_gradfac(domain->dimension, hvisc[i][j]);
  // without viscosity the pair is the repulsion alone: reaching out to h would only list
  // (and visit every step) pairs whose force is exactly zero, as the solid-solid contact's
  // are beyond the lattice spacing
  cut[i][j] = mu[i][j] > 0.0 ? MAX(rc, hvisc[i][j]) : rc;
  // the force pass's per-pair constants, each the value its formula took per pair before
  rstar_sq[i][j] = rstar[i][j] * rstar[i][j];
  coincide_sq[i][j] = COINCIDE * COINCIDE * rstar[i][j] * rstar[i][j];
  visc_sq[i][j] = mu[i][j] > 0.0 ? hvisc[i][j] * hvisc[i][j] : 0.0;
  twomu[i][j] = 2.0 * mu[i][j];
  for (double **a :
       {kwall, rstar, mu, hvisc, rcrep_sq, gradfac, cut, rstar_sq, coincide_sq, visc_sq, twomu})
    a[j][i] = a[i][j];
  computed[i][j] = 1;
  return cut[i][j];
}

/* ----------------------------------------------------------------------
   at a run start: this style couples fluid to solids, so no pair of it
   may join two fluid types (they would get the wall repulsion and a second
   viscous force on top of dmp/sph's), and neigh_modify exclude may not
   remove its fluid-solid pairs
------------------------------------------------------------------------- */

void PairDMPFSI::setup()
{
  const std::vector<int> presence = DMP::type_presence(lmp, vest_groupbit);
  const int n = atom->ntypes;
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++)
      if (computed[i][j] && (presence[i] & 1) && (presence[j] & 1))
        error->all(FLERR,
                   "pair_coeff {} {} for dmp/fsi: both types hold fluid particles (a moving fix "
                   "dmp/sph integrates them), but dmp/fsi couples fluid to solid particles: "
                   "these fluid pairs would get the wall repulsion and a second viscous force on "
                   "top of dmp/sph's; give dmp/fsi the fluid-solid pairs only (e.g. 'pair_coeff "
                   "1 3 dmp/fsi ...' with fluid type 1 and solid type 3)",
                   i, j);
  DMP::check_exclusions(lmp, "pair_style dmp/fsi", computed, takes_part, vest_groupbit, presence);
}

/* ----------------------------------------------------------------------
   repulsive 12-6 force over r, and its energy shifted to 0 at the cutoff
------------------------------------------------------------------------- */

double PairDMPFSI::repulsion(int itype, int jtype, double rsq, double &energy) const
{
  energy = 0.0;
  if (rsq >= rcrep_sq[itype][jtype]) return 0.0;
  const double s2 = rstar_sq[itype][jtype] / rsq;
  const double s6 = s2 * s2 * s2;
  const double k = kwall[itype][jtype];
  energy = k * (s6 * s6 - s6 + 0.25);
  return k * (12.0 * s6 * s6 - 6.0 * s6) / rsq;
}

/* ----------------------------------------------------------------------
   the force pass, with the dimension, newton and tallying known at compile
   time. The operations on each pair, and their order, are those of the
   formulas in the file's header as first written (one repulsion() call,
   one division by rho_i rho_j): splitting the loop by case changes how
   fast it runs, not a bit of its result
------------------------------------------------------------------------- */

void PairDMPFSI::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // solids: every atom of these type pairs that no moving fix dmp/sph integrates
  double **uvel = viscous_velocities(hvisc, takes_part);

  const bool three = domain->dimension == 3;
  const bool newton = force->newton_pair;
  if (evflag) {
    if (three)
      eval<3, 1>(uvel, newton);
    else
      eval<2, 1>(uvel, newton);
  } else {
    if (three)
      eval<3, 0>(uvel, newton);
    else
      eval<2, 0>(uvel, newton);
  }
  if (vflag_fdotr) virial_fdotr_compute();
}

template <int DIM, int EVFLAG> void PairDMPFSI::eval(double **uvel, bool newton)
{
  double **x = atom->x;
  double **f = atom->f;
  const double *rho = DMP::state_rho(atom, state);
  const int *type = atom->type;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int nlocal = atom->nlocal;
  const double *special_lj = force->special_lj;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int jnum = numneigh[i];
    // most fluid particles are nowhere near a solid: nothing to do for them
    if (jnum == 0) continue;
    const int *jlist = firstneigh[i];
    const int nin = within_cutoff<DIM>(i, jlist, jnum);
    if (nin == 0) continue;
    const int itype = type[i];
    const double m_i = rmass ? rmass[i] : mass[itype];
    const double rho_i = rho[i];
    const double xi = x[i][0], yi = x[i][1], zi = DIM == 3 ? x[i][2] : 0.0;
    const double *ui = uvel[i];
    double *fi = f[i];
    const double *coincide_i = coincide_sq[itype];
    const double *visc_sq_i = visc_sq[itype];
    const double *twomu_i = twomu[itype];
    const double *hvisc_i = hvisc[itype];
    const double *gradfac_i = gradfac[itype];
    for (int k = 0; k < nin; k++) {
      const int jraw = jlist[inside[k]];
      // bonded neighbours inside one solid body are weighted by special_bonds
      // lj (0 for 1-2 neighbours: the springs alone act between them)
      const double factor = special_lj[sbmask(jraw)];
      if (factor == 0.0) continue;
      const int j = jraw & NEIGHMASK;
      const int jtype = type[j];
      const double del[3] = {xi - x[j][0], yi - x[j][1], DIM == 3 ? zi - x[j][2] : 0.0};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      if (rsq < coincide_i[jtype]) overlap_error(i, j, rsq);

      double evdwl = 0.0;
      const double frep = repulsion(itype, jtype, rsq, evdwl);

      double fvisc = 0.0;
      // visc_sq: h^2 where the pair has a viscosity, 0 (never true) where it has none
      if (rsq < visc_sq_i[jtype]) {
        if (!(rho_i > 0.0) || !(rho[j] > 0.0)) density_error(i, j);
        const double m_j = rmass ? rmass[j] : mass[jtype];
        const double dh = hvisc_i[jtype] - sqrt(rsq);
        const double wfd = gradfac_i[jtype] * dh * dh;
        fvisc = twomu_i[jtype] * m_i * m_j / (rho_i * rho[j]) * wfd;
      }

      const double *uj = uvel[j];
      double fij[3];
      for (int d = 0; d < DIM; d++) fij[d] = factor * (del[d] * frep + (ui[d] - uj[d]) * fvisc);
      if (DIM == 2) fij[2] = 0.0;
      for (int d = 0; d < DIM; d++) fi[d] += fij[d];
      if (newton || j < nlocal)
        for (int d = 0; d < DIM; d++) f[j][d] -= fij[d];
      if (EVFLAG)
        ev_tally_xyz(i, j, nlocal, newton, factor * evdwl, 0.0, fij[0], fij[1], fij[2], del[0],
                     del[1], del[2]);
    }
  }
}

/* ----------------------------------------------------------------------
   the run stops on these; kept out of the loop, which only tests for them
------------------------------------------------------------------------- */

void PairDMPFSI::overlap_error(int i, int j, double rsq)
{
  error->one(FLERR,
             "pair_style dmp/fsi: atoms {} and {} are {} apart, below {} r*: overlapping "
             "fluid and solid particles; check the input geometry or reduce the time step",
             atom->tag[i], atom->tag[j], sqrt(rsq), COINCIDE);
}

void PairDMPFSI::density_error(int i, int j)
{
  const double *rho = DMP::state_rho(atom, state);
  error->one(FLERR,
             "pair_style dmp/fsi: atom {} or {} has density {} / {}; solid particles need "
             "a density too (d_rho, e.g. the fluid's rho0) for the viscous coupling",
             atom->tag[i], atom->tag[j], rho[i], rho[j]);
}

/* ----------------------------------------------------------------------
   the positions in jlist of i's neighbours closer than the cutoff, in the
   list's order, into inside[]; returns their count. Why a pass of its own:
   about a third of a list's pairs lie in the skin, and in a moving fluid
   which ones is a coin toss, so a branch per pair on the distance is
   mispredicted often; here the test is an addition, and the force pass
   sees only the pairs that interact (the same pairs, in the same order)
------------------------------------------------------------------------- */

template <int DIM> int PairDMPFSI::within_cutoff(int i, const int *jlist, int jnum)
{
  if (jnum > (int) inside.size()) inside.resize(jnum);
  int *in = inside.data();
  double **x = atom->x;
  const int *type = atom->type;
  const double *cutsq_i = cutsq[type[i]];
  const double xi = x[i][0], yi = x[i][1], zi = DIM == 3 ? x[i][2] : 0.0;
  int n = 0;
  for (int jj = 0; jj < jnum; jj++) {
    const int j = jlist[jj] & NEIGHMASK;
    const double *xj = x[j];
    const double dx = xi - xj[0], dy = yi - xj[1], dz = DIM == 3 ? zi - xj[2] : 0.0;
    in[n] = jj;
    n += (dx * dx + dy * dy + dz * dz) < cutsq_i[type[j]];
  }
  return n;
}

/* ----------------------------------------------------------------------
   single(): the conservative repulsion only (the viscous part depends on
   velocities, which single() does not see)
------------------------------------------------------------------------- */

double PairDMPFSI::single(int, int, int itype, int jtype, double rsq, double, double factor_lj,
                          double &fforce)
{
  double energy = 0.0;
  fforce = factor_lj * repulsion(itype, jtype, rsq, energy);
  return factor_lj * energy;
}

void PairDMPFSI::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  DMP::write_pair_coeffs(fp, atom->ntypes, setflag, {kwall, rstar, mu, hvisc});
}

void PairDMPFSI::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  DMP::read_pair_coeffs(lmp, fp, atom->ntypes, setflag, {kwall, rstar, mu, hvisc});
}
