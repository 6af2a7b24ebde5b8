/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   The few LAMMPS interfaces that changed between the versions dmpvalve
   builds against. CMake probes the LAMMPS tree and defines
   DMP_HAVE_FORWARD_COMM_OBJECT when Comm::forward_comm(Pair *) exists
   (LAMMPS 24 Mar 2022 and later; older trees have forward_comm_pair() and
   forward_comm_fix(), likewise for reverse_comm),
   and DMP_HAVE_GET_FIX_BY_STYLE when Modify::get_fix_by_style() does
   (not in 29 Sep 2021, which offers only the nfix / fix[] arrays).
------------------------------------------------------------------------- */

#ifndef DMP_COMPAT_H
#define DMP_COMPAT_H

#include "comm.h"
#include "fix.h"
#include "modify.h"

#include <cstring>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace DMP {

  template <typename T> inline void forward_comm(Comm *comm, T *obj)
  {
#ifdef DMP_HAVE_FORWARD_COMM_OBJECT
    comm->forward_comm(obj);
#else
    comm->forward_comm_pair(obj);
#endif
  }

  template <typename T> inline void reverse_comm(Comm *comm, T *obj)
  {
#ifdef DMP_HAVE_FORWARD_COMM_OBJECT
    comm->reverse_comm(obj);
#else
    comm->reverse_comm_pair(obj);
#endif
  }

  // a fix's own forward and reverse communication (comm_forward / comm_reverse values per atom)
  inline void forward_comm_fix(Comm *comm, Fix *fix)
  {
#ifdef DMP_HAVE_FORWARD_COMM_OBJECT
    comm->forward_comm(fix);
#else
    comm->forward_comm_fix(fix);
#endif
  }

  inline void reverse_comm_fix(Comm *comm, Fix *fix)
  {
#ifdef DMP_HAVE_FORWARD_COMM_OBJECT
    comm->reverse_comm(fix);
#else
    comm->reverse_comm_fix(fix);
#endif
  }

  // the fixes of exactly this style (no suffixed variant), in the order of Modify's list
  inline std::vector<Fix *> fixes_by_style(Modify *modify, const char *style)
  {
#ifdef DMP_HAVE_GET_FIX_BY_STYLE
    return modify->get_fix_by_style(std::string("^") + style + "$");
#else
    std::vector<Fix *> found;
    for (int i = 0; i < modify->nfix; i++)
      if (modify->fix[i] && strcmp(modify->fix[i]->style, style) == 0)
        found.push_back(modify->fix[i]);
    return found;
#endif
  }

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
