/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   fix dmp/sph: velocity-Verlet integration of SPH particles, their
   density and velocity estimate; "stationary" integrates density only
   (fixed wall particles). Doc: doc/fix_dmp_sph.md
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(dmp/sph,FixDMPSPH);
// clang-format on
#else

#ifndef DMP_FIX_DMP_SPH_H
#define DMP_FIX_DMP_SPH_H

#include "dmp_sph_state.h"
#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixDMPSPH : public Fix {
 public:
  FixDMPSPH(class LAMMPS *, int, char **);
  ~FixDMPSPH() override;

  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void setup_pre_force_respa(int, int) override;
  void initial_integrate_respa(int, int, int) override;
  void final_integrate_respa(int, int) override;
  void end_of_step() override;
  void reset_dt() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int maxsize_restart() override;
  int size_restart(int) override;
  double memory_usage() override;

  bool is_stationary() const { return stationary; }

 protected:
  // the values of the keywords, in the order of their lists in the constructor
  enum { VEST_INIT, VEST_KEEP };
  enum { DENSITY_PREDICT, DENSITY_HALFSTEP, DENSITY_AB2 };
  enum { DTLIMIT_ERROR, DTLIMIT_WARN, DTLIMIT_NONE };
  int stationary;     // 1: density only, x and v stay
  int vest_mode;      // VEST_INIT or VEST_KEEP
  int vest_ready;     // vest holds a valid estimate (set once, kept by restarts)
  int density;        // DENSITY_PREDICT, DENSITY_HALFSTEP or DENSITY_AB2
  int check_every;    // stability checks every N steps (0: none)
  double maxdev;      // largest |rho/rho0 - 1| tolerated by the checks
  int dtlimit;        // DTLIMIT_ERROR, _WARN or _NONE: what a dt above the acoustic limit gets
  int body_force;     // 'force FX FY FZ': a constant force on every atom of the group
  double fbody[3];
  double *drho_old;     // drho at the start of the step (ab2: also the next step's prev)
  double *drho_corr;    // ab2: the corrector's rate, 2 drho - drho_prev (initial to final)
  int nmax_old;         // drho_old's allocated length (new slots hold NaN: no history)
  double dtv, dtf;
  DMP::SPHStateIndex state;
  double *pair_rho0;          // rest density per type of pair dmp/sph (nullptr: none)
  double *pair_c0;            // its sound speed per type
  double h_crit, c_crit;      // h and c0 of the dmp/sph pair with the smallest h/c0
  double hv_crit, nu_crit;    // h and mu/rho0 of the dmp/sph pair with the smallest h^2/nu
  double nu_ac;               // the smallest mu/rho0 of the pairs with h/c0 = h_crit/c_crit
  int iv_crit, jv_crit;       // its types
  int dt_warned;
  int nlevels_respa;     // run_style respa levels (0: verlet)
  double *step_respa;    // time step of each respa level
  // 'inner GROUP': under respa only the atoms of this group (and of the fix's) take the
  // kicks and drifts of the inner levels; the others, which feel no inner-level force, are
  // kicked on the outer level and drift once per outer step. Checked every check_every
  // steps: an atom outside it with an inner-level force stops the run
  int inner_groupbit;
  std::string inner_group;
  int inner_all;    // the inner group holds every atom of the fix's group (the default)

  enum { VEST_SET, VEST_ADD, VEST_NONE };                  // what a velocity kick does to vest
  enum { KICK_ALL, KICK_INNER_ONLY, KICK_OUTER_DRIFT };    // which atoms, under 'inner'
  enum { DENS_NONE, DENS_BEGIN, DENS_END };    // the density update a Verlet kick folds in
  void density_begin(double dt);
  void density_end(double dt);
  // one atom's share of density_begin / density_end (which the Verlet kicks fold in):
  // dtrho is density_begin_step(dt), half is dt/2
  double density_begin_step(double dt) const;
  void density_begin_atom(int i, double *rho, const double *drho, double dtrho);
  void density_end_atom(int i, double *rho, const double *drho, double half) const;
  template <int VEST, int BODY = 0, int INNER = KICK_ALL, int DENS = DENS_NONE>
  void kick(double dthalf, double dtdrift, double dtdrift_out = 0.0, double dtdens = 0.0);
  template <int DIM, int VEST, int BODY, int INNER, int DENS>
  void kick_dim(double dthalf, double dtdrift, double dtdrift_out, double dtdens);
  void add_body_force();
  void start_ab2_history();
  void check_inner_forces(int ilevel);
  void body_force_on(double *fi, double *vi, int dim) const;    // atom i's rows of f and v

  std::vector<double> dtfm_type;           // the kick's dthalf/m per type (atoms without rmass)
  std::vector<std::string> restart_ids;    // dmp/sph entries of a restart file read before us

  int keyword_choice(int narg, char **arg, int iarg, std::initializer_list<const char *> names);

  // the checks (fix_dmp_sph_checks.cpp)
  void find_pair_limits();
  void check_timestep(double vmax);
  double scheme_cfl_limit() const;
  void check_scheme_limit();
  void check_state(int at_start);
  void check_integrators();
  void check_group_types();
  void check_respa_level();
  void check_initial_density();
};

}    // namespace LAMMPS_NS

#endif
#endif
