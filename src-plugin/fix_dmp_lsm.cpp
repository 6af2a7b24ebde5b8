/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix ID group dmp/lsm [substeps N]

   Velocity Verlet for Lattice Spring Model bodies, with the springs
   sub-cycled: the impulse multiple-time-step scheme (r-RESPA, Tuckerman,
   Berne and Martyna 1992) with the bond forces Fb as the fast force and
   everything else (pair forces, other fixes' forces: the slow Fs) on the
   outer step dt. With h = dt/N, per step:

     v += dt/2 Fs/m                                    (slow half kick)
     N times:  v += h/2 Fb/m;  x += h v;  Fb(x);  v += h/2 Fb/m
     (Verlet computes every force at the new x)
     v += dt/2 Fs/m

   This is what run_style respa with the bonds on its inner level does for
   these atoms, without respa's passes over every atom at every level: the
   fluid and the coupling forces are computed once per step, and only the
   bodies' springs are evaluated between. The stock bond style keeps
   computing the bonds in Verlet's force pass (so f = Fs + Fb, and thermo's
   bond energy and virial are those of the step's positions). The fix needs
   the bond forces Fb alone too, for Fs = f - Fb and for the next step's
   first sub-step: bond_style dmp/spring hands over a copy of those it adds
   in that pass (BondDMPSpring::set_tap, armed in pre_force: the same
   numbers); any other bond style is evaluated alone once more after the
   pass (post_force). Inside the step the bonds are evaluated N - 1 times:
   N evaluations a step with dmp/spring, as respa makes. The last sub-step's
   closing half kick merges with the final slow half kick:

     final:   v += dt/2 (f - Fb)/m + h/2 Fb/m
     initial: v += dt/2 (f - Fb)/m + h/2 Fb/m;  x += h v;
              N - 1 times: ghosts' x; Fb(x); v += h Fb/m; x += h v

   With N = 1 the scheme is fix nve's, operation for operation (the bit-for-
   bit same run), and no extra bond evaluation is made.
------------------------------------------------------------------------- */

#include "fix_dmp_lsm.h"

#include "atom.h"
#include "bond.h"
#include "bond_dmp_spring.h"
#include "comm.h"
#include "dmp_compat.h"
#include "dmp_input_checks.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// the bond style writes its forces into atom->f; for the bonds alone, atom->f points at
// another array while it runs, and is given back however the call ends
class ForceArraySwap {
 public:
  ForceArraySwap(Atom *atom, double **other) : atom_(atom), saved_(atom->f) { atom->f = other; }
  ~ForceArraySwap() { atom_->f = saved_; }
  ForceArraySwap(const ForceArraySwap &) = delete;
  ForceArraySwap &operator=(const ForceArraySwap &) = delete;

 private:
  Atom *atom_;
  double **saved_;
};
}    // namespace

/* ---------------------------------------------------------------------- */

FixDMPLSM::FixDMPLSM(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nsub(1), dtv(0.0), dtf(0.0), dts(0.0), dtfs(0.0), send_v(0),
    fbond(nullptr), nmax_fbond(0), tapped(nullptr)
{
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "substeps") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR,
                   "fix {} dmp/lsm: keyword 'substeps' needs a whole number N >= 1, the "
                   "springs' sub-steps per time step (e.g. 'substeps 3')",
                   id);
      const double value = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(value >= 1.0) || value != static_cast<double>(static_cast<int>(value)))
        error->all(FLERR,
                   "fix {} dmp/lsm: substeps {} must be a whole number >= 1 (the springs' "
                   "sub-steps per time step; 1: plain velocity Verlet, as fix nve)",
                   id, arg[iarg + 1]);
      nsub = static_cast<int>(value);
      iarg += 2;
    } else
      error->all(FLERR,
                 "fix {} dmp/lsm: unknown keyword '{}'; the only keyword is 'substeps N' (the "
                 "springs' sub-steps per time step)",
                 id, arg[iarg]);
  }
  time_integrate = 1;
  // the sub-steps move this group's atoms between the steps' communications: their ghosts'
  // positions go out after each sub-step, and with newton on for bonds the forces on ghosts
  // come back
  comm_forward = 3;
  comm_reverse = 3;
}

FixDMPLSM::~FixDMPLSM()
{
  release_tap();
  memory->destroy(fbond);
}

/* ---------------------------------------------------------------------- */

int FixDMPLSM::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= PRE_FORCE;
  mask |= POST_FORCE;
  mask |= FINAL_INTEGRATE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixDMPLSM::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR,
               "fix {} dmp/lsm sub-cycles the springs itself, under run_style verlet; with "
               "run_style respa its inner levels do that: use 'fix {} {} nve' there, or drop "
               "run_style respa and give this fix 'substeps N'",
               id, id, group->names[igroup]);
  if (nsub > 1) {
    if (!atom->molecular || !force->bond)
      error->all(FLERR,
                 "fix {} dmp/lsm: substeps {} sub-cycles the springs, but there is no bond "
                 "style (the LSM springs are bonds: 'bond_style harmonic'); without springs "
                 "use 'substeps 1'",
                 id, nsub);
    // accelerated variants tally into their own per-thread or device arrays, not atom->f
    const std::string style = force->bond_style;
    for (const char *suffix : {"/omp", "/kk", "/gpu", "/intel", "/opt"})
      if (style.find(suffix) != std::string::npos)
        error->all(FLERR,
                   "fix {} dmp/lsm: bond style '{}' is an accelerator variant, whose forces "
                   "this fix cannot take apart from the others; use the plain style (no '{}' "
                   "suffix, no -sf/-pk for bonds)",
                   id, style, suffix);
  }
  // A bond style with a dashpot (dmp/spring, gamma > 0) reads the ghosts' velocities. Verlet
  // sends them before its force pass, but the bonds evaluated between sub-steps would see the
  // ghosts' velocities of the step's start while their owners have been kicked since: the
  // damping force would then depend on which atoms are ghosts, i.e. on the decomposition
  // (and with newton off the two copies of a bond would disagree). So the sub-steps send
  // the velocities with the positions; Comm sizes its buffers after the fixes' init().
  send_v = (nsub > 1 && BondDMPSpring::reads_velocities(force->bond)) ? 1 : 0;
  comm_forward = send_v ? 6 : 3;
  check_integrators();
  reset_dt();
}

/* ----------------------------------------------------------------------
   an atom of the group moved by another integrator as well would take two
   steps per step (LAMMPS itself only warns)
------------------------------------------------------------------------- */

void FixDMPLSM::check_integrators()
{
  for (int k = 0; k < modify->nfix; k++) {
    Fix *other = modify->fix[k];
    if (other == this || !other->time_integrate) continue;
    const bigint both = DMP::count_in_all_groups(lmp, groupbit | other->groupbit);
    if (both > 0)
      error->all(FLERR,
                 "fix {} dmp/lsm: {} atoms of its group '{}' are also integrated by fix {} "
                 "({}, group '{}'): both would move them every step; give each body exactly "
                 "one integrator (fix dmp/lsm replaces fix nve on LSM bodies)",
                 id, both, group->names[igroup], other->id, other->style,
                 group->names[other->igroup]);
  }
}

/* ---------------------------------------------------------------------- */

void FixDMPLSM::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
  dts = update->dt / nsub;
  dtfs = 0.5 * dts * force->ftm2v;
}

/* ----------------------------------------------------------------------
   the run's forces are in: the bonds alone at these positions, for the
   first sub-step of the first step
------------------------------------------------------------------------- */

void FixDMPLSM::setup(int /*vflag*/)
{
  // a run that stopped between pre_force and post_force (an error in the force pass) left
  // the tap set
  release_tap();
  list_group();
  if (nsub > 1) bond_forces();
}

/* ----------------------------------------------------------------------
   the owned atoms of the group, in LAMMPS's current order
------------------------------------------------------------------------- */

void FixDMPLSM::list_group()
{
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  mine.clear();
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) mine.push_back(i);
  // fbond's owned rows that are written or read: the group and the bonds' owned atoms, each
  // once (the bond list is rebuilt with the neighbour lists, when this is called)
  rows = mine;
  if (nsub > 1 && atom->molecular) {
    int **bondlist = neighbor->bondlist;
    for (int n = 0; n < neighbor->nbondlist; n++)
      for (int k = 0; k < 2; k++)
        if (bondlist[n][k] < nlocal) rows.push_back(bondlist[n][k]);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
}

/* ---------------------------------------------------------------------- */

void FixDMPLSM::initial_integrate(int /*vflag*/)
{
  if (nsub == 1) {
    kick_drift(dtf, dtf, 1);
    return;
  }
  kick_drift(dtf, dtfs, 1);
  for (int k = 1; k < nsub; k++) {
    DMP::forward_comm_fix(comm, this);
    bond_forces();
    kick_drift(0.0, 2.0 * dtfs, 1);
  }
}

/* ----------------------------------------------------------------------
   before Verlet's force pass: where the bond style is dmp/spring (alone,
   not a sub-style of hybrid, which would hand over only its own bonds'
   forces), let it write the bond forces into fbond as well. One tap per
   style: a second fix dmp/lsm finds it taken and evaluates its own
------------------------------------------------------------------------- */

void FixDMPLSM::pre_force(int /*vflag*/)
{
  // atoms are reordered only where the lists were rebuilt this step, before this call
  if (neighbor->ago == 0) list_group();
  if (nsub == 1) return;
  auto *spring = dynamic_cast<BondDMPSpring *>(force->bond);
  if (!spring || spring->tapped()) return;
  clear_fbond();
  spring->set_tap(fbond);
  tapped = spring;
}

/* ---------------------------------------------------------------------- */

void FixDMPLSM::post_force(int /*vflag*/)
{
  if (nsub == 1) return;
  if (tapped) {
    tapped->set_tap(nullptr);
    tapped = nullptr;
    if (force->newton_bond) DMP::reverse_comm_fix(comm, this);
  } else
    bond_forces();
}

/* ----------------------------------------------------------------------
   the tap points at this fix's fbond: take it back wherever it may still be
   set (the fix is deleted, or a run stopped inside the force pass). The
   style is looked up again: the one tapped may have been replaced since
------------------------------------------------------------------------- */

void FixDMPLSM::release_tap()
{
  tapped = nullptr;
  if (!fbond || !force || !force->bond) return;
  auto *spring = dynamic_cast<BondDMPSpring *>(force->bond);
  if (spring && spring->tapped() == fbond) spring->set_tap(nullptr);
}

/* ---------------------------------------------------------------------- */

void FixDMPLSM::final_integrate()
{
  if (nsub == 1)
    kick_drift(dtf, dtf, 0);
  else
    kick_drift(dtf, dtfs, 0);
}

/* ----------------------------------------------------------------------
   v += (slow_kick (f - Fb) + bond_kick Fb)/m, then x += h v if drift.
   With N = 1 (slow_kick == bond_kick, no Fb) this is fix nve's update of
   v and x, operation for operation. The first 'dimension' components: in
   2D the bodies stay in the plane without fix enforce2d's pass
------------------------------------------------------------------------- */

void FixDMPLSM::kick_drift(double slow_kick, double bond_kick, int drift)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int dim = domain->dimension;
  const double dtdrift = (nsub == 1) ? dtv : dts;

  for (const int i : mine) {
    const double m = rmass ? rmass[i] : mass[type[i]];
    if (nsub == 1) {
      const double dtfm = slow_kick / m;
      for (int d = 0; d < dim; d++) v[i][d] += dtfm * f[i][d];
    } else {
      const double slow = slow_kick / m, fast = bond_kick / m;
      if (slow_kick != 0.0)
        for (int d = 0; d < dim; d++)
          v[i][d] += slow * (f[i][d] - fbond[i][d]) + fast * fbond[i][d];
      else
        for (int d = 0; d < dim; d++) v[i][d] += fast * fbond[i][d];
    }
    if (drift)
      for (int d = 0; d < dim; d++) x[i][d] += dtdrift * v[i][d];
  }
}

/* ----------------------------------------------------------------------
   the bond style's forces alone at the current positions (ghosts' too),
   into fbond; with newton on for bonds, the ghosts' share summed onto
   their owners. No energy or virial: those of the step come from Verlet's
   own force pass
------------------------------------------------------------------------- */

void FixDMPLSM::bond_forces()
{
  clear_fbond();
  {
    ForceArraySwap swap(atom, fbond);
    force->bond->compute(0, 0);
  }
  if (force->newton_bond) DMP::reverse_comm_fix(comm, this);
}

/* ----------------------------------------------------------------------
   fbond sized for every atom and zeroed where the bond style writes or
   this fix reads
------------------------------------------------------------------------- */

void FixDMPLSM::clear_fbond()
{
  if (atom->nmax > nmax_fbond) {
    memory->destroy(fbond);
    nmax_fbond = atom->nmax;
    memory->create(fbond, nmax_fbond, 3, "dmp/lsm:fbond");
  }
  // zero only the rows the bond style writes or this fix reads: the owned atoms of the bonds
  // and the group (an atom of it without a bond reads zero), listed in list_group(), and the
  // ghosts (all of them go back to their owners with newton on); not every atom of the fluid
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  if (nall > nlocal) memset(&fbond[nlocal][0], 0, sizeof(double) * 3 * (nall - nlocal));
  for (const int i : rows) fbond[i][0] = fbond[i][1] = fbond[i][2] = 0.0;
}

/* ----------------------------------------------------------------------
   the ghosts' positions after a sub-step, with the periodic images' shift
   (pbc as LAMMPS's Comm gives it: x, y, z, then the yz, xz, xy tilts),
   and their velocities where the bond style reads them (init())
------------------------------------------------------------------------- */

int FixDMPLSM::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
{
  double **x = atom->x;
  double **v = atom->v;
  double shift[3] = {0.0, 0.0, 0.0};
  if (pbc_flag) {
    if (domain->triclinic) {
      shift[0] = pbc[0] * domain->xprd + pbc[5] * domain->xy + pbc[4] * domain->xz;
      shift[1] = pbc[1] * domain->yprd + pbc[3] * domain->yz;
      shift[2] = pbc[2] * domain->zprd;
    } else {
      shift[0] = pbc[0] * domain->xprd;
      shift[1] = pbc[1] * domain->yprd;
      shift[2] = pbc[2] * domain->zprd;
    }
  }
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    buf[m++] = x[j][0] + shift[0];
    buf[m++] = x[j][1] + shift[1];
    buf[m++] = x[j][2] + shift[2];
    if (send_v) {
      buf[m++] = v[j][0];
      buf[m++] = v[j][1];
      buf[m++] = v[j][2];
    }
  }
  return m;
}

void FixDMPLSM::unpack_forward_comm(int n, int first, double *buf)
{
  double **x = atom->x;
  double **v = atom->v;
  int m = 0;
  for (int i = first; i < first + n; i++) {
    x[i][0] = buf[m++];
    x[i][1] = buf[m++];
    x[i][2] = buf[m++];
    if (send_v) {
      v[i][0] = buf[m++];
      v[i][1] = buf[m++];
      v[i][2] = buf[m++];
    }
  }
}

/* ---------------------------------------------------------------------- */

int FixDMPLSM::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    buf[m++] = fbond[i][0];
    buf[m++] = fbond[i][1];
    buf[m++] = fbond[i][2];
  }
  return m;
}

void FixDMPLSM::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int j = list[k];
    fbond[j][0] += buf[m++];
    fbond[j][1] += buf[m++];
    fbond[j][2] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

double FixDMPLSM::memory_usage()
{
  return 3.0 * sizeof(double) * nmax_fbond;
}
