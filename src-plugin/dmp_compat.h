/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   The few LAMMPS interfaces that changed between the versions dmpvalve
   builds against. CMake probes the LAMMPS tree and defines
   DMP_HAVE_FORWARD_COMM_OBJECT when Comm::forward_comm(Pair *) exists
   (LAMMPS 24 Mar 2022 and later); older trees have forward_comm_pair().
------------------------------------------------------------------------- */

#ifndef DMP_COMPAT_H
#define DMP_COMPAT_H

#include "comm.h"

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

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
