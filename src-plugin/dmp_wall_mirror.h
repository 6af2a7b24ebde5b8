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
------------------------------------------------------------------------- */

#ifndef DMP_WALL_MIRROR_H
#define DMP_WALL_MIRROR_H

#include "dmp_sph_state.h"
#include "pointers.h"

#include <vector>

namespace LAMMPS_NS {
class NeighList;
class Pair;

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
    void compute(Pair *pair, NeighList *list, double **support, const int *takes_part,
                 int fluid_groupbit, const SPHStateIndex &state);

    // velocity for the viscous term, valid after compute(): [nall][3]
    double **uvisc;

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
  };

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
