/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix ID group dmp/contract F axis section1 G1 section2 G2
                              [period T] [waveform square|smooth]
                              [distribute peratom|total] [start t0]

   Each atom of the active section gets a force of magnitude f(t) along y,
   pointing toward the channel axis y = axis. The phase comes from the
   simulation time (update->atime), not from a step counter, so a change of
   time step continues the cycle where it was. LAMMPS before 2022 does not
   store the time in restart files, so the fix stores it itself (restart
   global state) and, once restarted, continues from that time.
     square:  section 1 gets F during [0, T/2) of each cycle, section 2
              during [T/2, T)
     smooth:  section 1 gets F sin^2(2 pi t / T) in the first half, section
              2 the same in the second half: no force jumps, the same
              alternation
------------------------------------------------------------------------- */

#include "fix_dmp_contract.h"

#include "dmp_input_checks.h"
#include "dmp_restart_checks.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "group.h"
#include "math_const.h"
#include "modify.h"
#include "respa.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { SQUARE, SMOOTH };
enum { PERATOM, TOTAL };

/* ----------------------------------------------------------------------
   the force points toward the axis from either side, so the walls squeeze
   the lumen only if the axis lies between them: with every atom of both
   sections on one side (an axis outside both walls: a y given in other
   units, or F and axis swapped) the force pushes the whole wall one way
------------------------------------------------------------------------- */

static void check_axis_between_walls(LAMMPS *lmp, const char *id, const int bits[2], double axis)
{
  const double *const *x = lmp->atom->x;
  const int *mask = lmp->atom->mask;
  double mine[4] = {0.0, 0.0, -HUGE_VAL, -HUGE_VAL};    // atoms, above, -ymin, ymax
  for (int i = 0; i < lmp->atom->nlocal; i++) {
    if ((mask[i] & bits[0]) != bits[0] && (mask[i] & bits[1]) != bits[1]) continue;
    mine[0] += 1.0;
    if (x[i][1] > axis) mine[1] += 1.0;
    mine[2] = std::max(mine[2], -x[i][1]);
    mine[3] = std::max(mine[3], x[i][1]);
  }
  double all[4];
  MPI_Allreduce(&mine[0], &all[0], 2, MPI_DOUBLE, MPI_SUM, lmp->world);
  MPI_Allreduce(&mine[2], &all[2], 2, MPI_DOUBLE, MPI_MAX, lmp->world);
  if (all[1] > 0.0 && all[1] < all[0]) return;
  const bool above = all[1] > 0.0;
  lmp->error->all(FLERR,
                  "fix {} dmp/contract: the axis y = {} lies outside both walls: the {} atoms "
                  "of the two sections lie from y = {} to {}, all {} it, so the force would "
                  "push them all {} instead of squeezing the lumen; give the y of the "
                  "channel's axis, between the walls (the valve scene's yaxis), as the second "
                  "argument after F",
                  id, axis, (bigint) all[0], -all[2], all[3], above ? "above" : "below",
                  above ? "down" : "up");
}

/* ---------------------------------------------------------------------- */

FixDMPContract::FixDMPContract(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), period(3.0), tstart(0.0), waveform(SQUARE), distribute(PERATOM)
{
  if (narg < 9)
    error->all(FLERR,
               "fix {} dmp/contract needs 'F axis section1 G1 section2 G2', got {} arguments; "
               "example: fix pulse flexible dmp/contract 0.008 0.0 section1 flex1 section2 flex2",
               id, narg - 3);
  fmag = utils::numeric(FLERR, arg[3], false, lmp);
  axis = utils::numeric(FLERR, arg[4], false, lmp);
  if (!(fmag >= 0.0))
    error->all(FLERR, "fix {} dmp/contract: force F = {} must be >= 0 (it points toward the axis)",
               id, fmag);
  for (int s = 0; s < 2; s++) {
    const char *key = (s == 0) ? "section1" : "section2";
    if (strcmp(arg[5 + 2 * s], key) != 0)
      error->all(FLERR, "fix {} dmp/contract: expected '{}' as argument {}, got '{}'", id, key,
                 6 + 2 * s, arg[5 + 2 * s]);
    sec_group[s] = group->find(arg[6 + 2 * s]);
    if (sec_group[s] < 0)
      error->all(FLERR,
                 "fix {} dmp/contract: {} group '{}' does not exist; define it with the "
                 "group command first",
                 id, key, arg[6 + 2 * s]);
    sec_bit[s] = group->bitmask[sec_group[s]];
  }
  if (sec_group[0] == sec_group[1])
    error->all(FLERR,
               "fix {} dmp/contract: section1 and section2 are the same group '{}': its atoms "
               "would be pulled in both halves of every cycle, with no alternation; give the "
               "two flexible sections their own groups (e.g. 'group flex1 molecule 2' and "
               "'group flex2 molecule 3')",
               id, arg[6]);

  int iarg = 9;
  while (iarg < narg) {
    if (iarg + 2 > narg)
      error->all(FLERR, "fix {} dmp/contract: keyword '{}' needs a value", id, arg[iarg]);
    const char *key = arg[iarg], *val = arg[iarg + 1];
    if (strcmp(key, "period") == 0) {
      period = utils::numeric(FLERR, val, false, lmp);
      if (!(period > 0.0))
        error->all(FLERR, "fix {} dmp/contract: period {} must be > 0 (the paper: 3 s)", id,
                   period);
    } else if (strcmp(key, "waveform") == 0) {
      if (strcmp(val, "square") == 0)
        waveform = SQUARE;
      else if (strcmp(val, "smooth") == 0)
        waveform = SMOOTH;
      else
        error->all(FLERR, "fix {} dmp/contract: waveform '{}' is not 'square' or 'smooth'", id,
                   val);
    } else if (strcmp(key, "distribute") == 0) {
      if (strcmp(val, "peratom") == 0)
        distribute = PERATOM;
      else if (strcmp(val, "total") == 0)
        distribute = TOTAL;
      else
        error->all(FLERR, "fix {} dmp/contract: distribute '{}' is not 'peratom' or 'total'", id,
                   val);
    } else if (strcmp(key, "start") == 0) {
      tstart = utils::numeric(FLERR, val, false, lmp);
    } else
      error->all(FLERR,
                 "fix {} dmp/contract: unknown keyword '{}'; keywords: period, waveform, "
                 "distribute, start",
                 id, key);
    iarg += 2;
  }

  scalar_flag = 1;    // total force magnitude applied this step
  vector_flag = 1;    // force per atom on section 1 and section 2
  size_vector = 2;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  applied[0] = applied[1] = 0.0;
  sec_count[0] = sec_count[1] = 0;
  restart_global = 1;
  time_offset = 0.0;
  restored_time = -1.0;
  ilevel_respa = 0;
  respa_level_support = 1;    // fix_modify respa N moves the force to level N
  // a restart file read before this fix: its dmp/contract clocks must come back under their IDs
  restart_ids = DMP::restart_global_ids(lmp, "dmp/contract");
}

int FixDMPContract::setmask()
{
  return POST_FORCE | POST_FORCE_RESPA;
}

void FixDMPContract::init()
{
  // atoms of the section that are also in the fix group: those the force acts on
  for (int s = 0; s < 2; s++) {
    const int bits = sec_bit[s] | groupbit;
    bigint mine = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & bits) == bits) mine++;
    MPI_Allreduce(&mine, &sec_count[s], 1, MPI_LMP_BIGINT, MPI_SUM, world);
    if (sec_count[s] == 0)
      error->all(FLERR,
                 "fix {} dmp/contract: section {} group '{}' has no atoms in the fix "
                 "group '{}'",
                 id, s + 1, group->names[sec_group[s]], group->names[igroup]);
  }
  DMP::check_restart_ids(lmp, this, restart_ids, "its contraction clock");

  // an atom in both sections would be pulled in both halves of the cycle
  const bigint nboth = DMP::count_in_all_groups(lmp, sec_bit[0] | sec_bit[1] | groupbit);
  if (nboth > 0)
    error->all(FLERR,
               "fix {} dmp/contract: {} atoms of the fix group are in both section1 group '{}' "
               "and section2 group '{}': they would be pulled in both halves of every cycle; "
               "make the sections disjoint (e.g. 'group flex2 subtract flex2 flex1')",
               id, nboth, group->names[sec_group[0]], group->names[sec_group[1]]);

  // the force acts through the integrator that moves the wall: on atoms no fix integrates
  // (a flexible wall without its fix nve) it would do nothing. Without any integrator at all
  // nothing moves anyway (a force test), and the force is still reported
  int moved = 0;
  for (int k = 0; k < modify->nfix; k++)
    if (modify->fix[k]->time_integrate) moved |= modify->fix[k]->groupbit;
  for (int s = 0; s < 2 && moved; s++) {
    const int bits = sec_bit[s] | groupbit;
    bigint idle = 0, nidle = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & bits) == bits && !(atom->mask[i] & moved)) idle++;
    MPI_Allreduce(&idle, &nidle, 1, MPI_LMP_BIGINT, MPI_SUM, world);
    if (nidle > 0)
      error->all(FLERR,
                 "fix {} dmp/contract: {} of the {} atoms of section {} (group '{}') in the fix "
                 "group are moved by no time integrator, so the contraction force on them "
                 "would do nothing; integrate the flexible wall (e.g. 'fix lsm flexible nve'), "
                 "or leave its fixed atoms (anchors) out of the fix group",
                 id, nidle, sec_count[s], s + 1, group->names[sec_group[s]]);
  }

  const int sections[2] = {sec_bit[0] | groupbit, sec_bit[1] | groupbit};
  check_axis_between_walls(lmp, id, sections, axis);
  // each half of the cycle is one section's: it must last a time step at least
  if (0.5 * period < update->dt)
    error->all(FLERR,
               "fix {} dmp/contract: period {} is shorter than two time steps (dt = {}): each "
               "half of the cycle, one section's contraction, must last a step at least; give "
               "a period of many steps (the paper: 3 s)",
               id, period, update->dt);

  // run_style respa: the contraction changes over a cycle, not a sub-step, so it belongs
  // with the pair forces on the outermost level unless fix_modify respa says otherwise
  if (utils::strmatch(update->integrate_style, "^respa")) {
    const int outer = dynamic_cast<Respa *>(update->integrate)->nlevels - 1;
    ilevel_respa = (respa_level >= 0) ? std::min(respa_level, outer) : outer;
  }
}

void FixDMPContract::setup(int vflag)
{
  // first run after read_restart: continue the clock the restart file holds
  if (restored_time >= 0.0) {
    time_offset = 0.0;
    time_offset = restored_time - current_time();
    restored_time = -1.0;
  }
  if (utils::strmatch(update->integrate_style, "^verlet")) {
    post_force(vflag);
  } else {
    auto *respa = dynamic_cast<Respa *>(update->integrate);
    respa->copy_flevel_f(ilevel_respa);
    post_force_respa(vflag, ilevel_respa, 0);
    respa->copy_f_flevel(ilevel_respa);
  }
}

void FixDMPContract::post_force_respa(int vflag, int ilevel, int /*iloop*/)
{
  if (ilevel == ilevel_respa) post_force(vflag);
}

void FixDMPContract::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    const double t = current_time();
    const int size = sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&t, sizeof(double), 1, fp);
  }
}

void FixDMPContract::restart(char *buf)
{
  restored_time = ((const double *) buf)[0];
}

/* ----------------------------------------------------------------------
   simulation time of the current step: atime is kept by LAMMPS across
   restarts and time step changes
------------------------------------------------------------------------- */

double FixDMPContract::current_time() const
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt + time_offset;
}

double FixDMPContract::section_force(int s, double t) const
{
  if (t < tstart) return 0.0;
  const double phase = std::fmod(t - tstart, period) / period;    // in [0, 1)
  const int active = (phase < 0.5) ? 0 : 1;
  if (active != s) return 0.0;
  double f = fmag;
  if (waveform == SMOOTH) {
    const double sn = std::sin(2.0 * MathConst::MY_PI * phase);
    f *= sn * sn;
  }
  if (distribute == TOTAL) f /= (double) sec_count[s];
  return f;
}

void FixDMPContract::post_force(int /*vflag*/)
{
  const double t = current_time();
  double **x = atom->x;
  double **f = atom->f;
  const int *mask = atom->mask;
  for (int s = 0; s < 2; s++) {
    applied[s] = section_force(s, t);
    if (applied[s] == 0.0) continue;
    const int bits = sec_bit[s] | groupbit;
    for (int i = 0; i < atom->nlocal; i++)
      if ((mask[i] & bits) == bits) f[i][1] += (x[i][1] > axis) ? -applied[s] : applied[s];
  }
}

double FixDMPContract::compute_scalar()
{
  return applied[0] * sec_count[0] + applied[1] * sec_count[1];
}

double FixDMPContract::compute_vector(int n)
{
  return applied[n];
}
