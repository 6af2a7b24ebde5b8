/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   Mirrored wall velocities for the viscous no-slip term (Adami, Hu &
   Adams 2012, J. Comput. Phys. 231:7057), shared by dmp/sph (stationary
   and moving SPH walls) and dmp/fsi (LSM solids).

   A wall particle w enters the viscous term with u_w = 2 v_w - v~_w, where
   v~_w = sum_f vest_f W_wf / sum_f W_wf is the fluid velocity interpolated
   at w (Shepard). The velocity field then changes sign across the wall
   surface relative to the wall's own motion, which puts the no-slip point
   on that surface instead of somewhere inside the wall layers (first-order
   slip of O(dx) otherwise). Fluid particles keep u = vest.

   NoSlipPair: what the two pair styles whose viscous term meets walls or
   solids (dmp/sph, dmp/fsi) share: the 'noslip plain|mirror' keyword, the
   per-step velocities of the viscous term (vest of owned and ghost atoms,
   or the mirrored ones), their communication hooks and the restart
   settings that keep the noslip mode.
------------------------------------------------------------------------- */

#ifndef DMP_WALL_MIRROR_H
#define DMP_WALL_MIRROR_H

#include "dmp_sph_state.h"
#include "pair.h"
#include "pointers.h"

#include <vector>

namespace LAMMPS_NS {
class NeighList;

namespace DMP {

  class WallMirror : protected Pointers {
   public:
    explicit WallMirror(LAMMPS *lmp);
    ~WallMirror() override;

    // the pair list changed (new run, new style settings)
    void invalidate() { stale = 1; }

    // Fills uvisc for owned and ghost atoms. fluid: atoms in fluid_groupbit;
    // wall: atoms of a type with takes_part[type] outside it. support[i][j]
    // is the kernel support of the type pair. Needs rho/vest of ghosts
    // already forward-communicated. Calls back pair for communication.
    // walls_only: uvisc is filled for the walls and the ghosts only, and the
    // caller takes vest for every other atom (is_wall() tells them apart): the
    // fluid's velocities are not copied once more every step
    void compute(Pair *pair, NeighList *list, double **support, const int *takes_part,
                 int fluid_groupbit, const SPHStateIndex &state, bool walls_only);

    // velocity for the viscous term, valid after compute(): [nall][3] (with
    // walls_only, the rows of walls and ghosts)
    double **uvisc;

    // the atom takes the mirrored velocity (a wall), with compute()'s arguments
    static bool is_wall(int type, int mask, const int *takes_part, int fluid_groupbit)
    {
      return takes_part[type] && !(mask & fluid_groupbit);
    }

    // the pair's pack/unpack hooks delegate here while comm_active()
    bool comm_active() const { return stage != IDLE; }
    int pack_forward(int n, const int *list, double *buf) const;
    void unpack_forward(int n, int first, const double *buf);
    int pack_reverse(int n, int first, double *buf) const;
    void unpack_reverse(int n, const int *list, const double *buf);
    static constexpr int FORWARD_SIZE = 3;
    static constexpr int REVERSE_SIZE = 4;

    double memory_usage() const;

   private:
    enum { IDLE, FORWARD, REVERSE };
    int stage;
    int stale;
    int nmax;
    double **wallsum;              // Shepard sums: 3 velocity components, then the weight
    std::vector<int> wallpairs;    // fluid-wall pairs of the current list, as (i, j)
    std::vector<int> walls;        // the owned walls, in the order of the current list's atoms
    // what pack_forward needs to tell walls from fluid during compute()
    const int *comm_takes_part;
    int comm_fluid_groupbit;
    double **comm_vest;
  };

  class NoSlipPair : public Pair {
   public:
    // name: the style as pair_style names it ("dmp/sph"), for messages
    NoSlipPair(LAMMPS *lmp, const char *name);
    ~NoSlipPair() override;

    // forward: rho and vest (DMP::pack_rho_vest), or the mirror's uvisc while it
    // communicates; reverse: the mirror's Shepard sums, or the style's own (reverse_own)
    int pack_forward_comm(int, int *, double *, int, int *) override;
    void unpack_forward_comm(int, int, double *) override;
    int pack_reverse_comm(int, int, double *) override;
    void unpack_reverse_comm(int, int *, double *) override;

    // the noslip mode (the coefficients are the style's)
    void write_restart_settings(FILE *) override;
    void read_restart_settings(FILE *) override;

   protected:
    enum { NOSLIP_PLAIN, NOSLIP_MIRROR };
    int noslip;    // how wall or solid particles enter the viscous term

    const char *style_name;
    DMP::SPHStateIndex state;
    int vest_groupbit;     // atoms integrated by a non-stationary fix dmp/sph
    WallMirror *mirror;    // noslip mirror: wall velocities of the viscous term

    // pair_style STYLE [noslip plain|mirror]: sets noslip, plain unless given (every
    // pair_style line starts from plain). coeff_hint closes the message for an unknown
    // word, e.g. "the SPH parameters go in 'pair_coeff I J rho0 c0 mu h'". Not strict
    // (dmp/sph): the keyword may repeat, the last counts, and each error names the faulty
    // word; strict (dmp/fsi): nothing or exactly 'noslip plain|mirror', and any other
    // argument list gets one message that quotes its first word.
    void parse_noslip(int narg, char **arg, bool strict, const char *coeff_hint);

    // per step, before the pair loop: vest = v for the owned atoms no moving fix dmp/sph
    // integrates, the ghosts' rho and vest, and with noslip mirror the mirrored velocities
    // of the atoms of types with takes_part[type] outside vest_groupbit (support: the
    // kernel support per type pair). Returns the velocity of the viscous term of owned and
    // ghost atoms: the mirror's uvisc with noslip mirror, otherwise vest.
    // walls_only: as WallMirror::compute's (the caller takes vest for the fluid's rows)
    double **viscous_velocities(double **support, const int *takes_part, bool walls_only = false);

    // the style's own reverse communication, outside the mirror's (default: none)
    virtual int pack_reverse_own(int, int, double *) { return 0; }
    virtual void unpack_reverse_own(int, int *, double *) {}
  };

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
