/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The pruned neighbour list of pair_style dmp/sph (keyword 'prune',
   doc/pair_dmp_sph.md): LAMMPS's half list cut to the pairs closer than
   h + delta, in its order. It is pruned again when LAMMPS rebuilds its
   list or any atom (owned or ghost) has moved PRUNE_MOVE delta since,
   before a pair left out could come within h: the pair loop then sees
   every interacting pair in LAMMPS's order, and the forces are bit for
   bit those of the full list. The prune also counts the pairs of SPH
   particles that have paired (closer than PAIRED h) and warns once per run.
------------------------------------------------------------------------- */

#ifndef DMP_SPH_PRUNE_H
#define DMP_SPH_PRUNE_H

#include "pointers.h"

namespace LAMMPS_NS {
class NeighList;

namespace DMP {

  class SPHPrunedList : protected Pointers {
   public:
    explicit SPHPrunedList(LAMMPS *lmp);
    ~SPHPrunedList() override;

    // at a run's setup: the margin delta (0: no pruned list, the loop takes LAMMPS's), and
    // no prune yet, no statistics, no warning given
    void reset(double delta);
    double margin() const { return delta; }

    // the atoms are those of the last prune: LAMMPS has not rebuilt its list since (nor
    // moved atoms between ranks or changed the ghosts), so the positions line up with x
    bool same_atoms() const;
    // the positions at the last prune (DIM per atom, owned + ghost) where the atoms are the
    // same, for the packing pass to measure how far they moved; nullptr otherwise
    const double *positions_to_track() const;
    // the largest squared displacement since the prune, found by the packing pass
    void record_motion(double movedsq_) { movedsq = movedsq_; }
    // LAMMPS built a new list, or an atom moved more than PRUNE_MOVE delta since the prune
    bool stale() const;

    // keep of list the pairs closer than cut[itype][jtype] + delta and remember where every
    // atom is; count the pairs closer than core_rc (core: the core is on) and those of two
    // types with has_eos closer than PAIRED h
    void prune(NeighList *list, double **cut, double **core_rc, bool core, const int *has_eos);

    // the pruned list, as LAMMPS's numneigh and firstneigh (with LAMMPS's special bits)
    int *numneigh;
    int **firstneigh;
    // prunes, pairs kept, pairs in LAMMPS's list, pairs closer than PAIRED h, pairs in the
    // core (sums over the ranks, at each rank's last prune): compute pair dmp/sph's vector
    double stats[5];

    double memory_usage() const;

   private:
    double delta;         // the margin; 0 when off
    int *pairs;           // storage of the kept j's
    double *x0;           // positions at the last prune, owned + ghost
    double movedsq;       // largest squared displacement since, from the packing pass
    int nmax, nall;       // atoms the per-atom arrays hold; owned + ghost at the prune
    bigint nmax_pairs;    // j's pairs holds
    bigint ncalls;        // neighbor->ncalls at the last prune (-1: none yet)
    int paired_warned;    // this run's warning about paired particles was given

    void grow(bigint total);
    void warn_paired(double paired, int pi, int pj, double pr, bool core);
  };

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
