/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   Checks of what a restart file holds (dmp_restart_checks.h).
------------------------------------------------------------------------- */

#include "dmp_restart_checks.h"

#include "dmp_compat.h"

#include "error.h"
#include "fix.h"
#include "lammps.h"
#include "modify.h"

#include <cstring>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   the restart file's fix lists (Modify keeps them protected until the
   first init consumes them): read through pointers to members, formed in
   a class derived from Modify, which may name them
------------------------------------------------------------------------- */

namespace {
struct RestartLists : public Modify {
  static char **ids(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::id_restart_peratom)
                   : m->*(&RestartLists::id_restart_global);
  }
  static char **styles(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::style_restart_peratom)
                   : m->*(&RestartLists::style_restart_global);
  }
  static int *used(Modify *m, bool peratom)
  {
    return peratom ? m->*(&RestartLists::used_restart_peratom)
                   : m->*(&RestartLists::used_restart_global);
  }
};
}    // namespace

void DMP::check_restart_state(LAMMPS *lmp, const char *caller)
{
  Modify *modify = lmp->modify;
  const int n = modify->nfix_restart_peratom;
  if (n <= 0) return;
  char **ids = RestartLists::ids(modify, true);
  char **styles = RestartLists::styles(modify, true);
  const int *used = RestartLists::used(modify, true);
  std::string lost;
  for (int i = 0; i < n && lost.empty(); i++)
    if (!used[i] && strcmp(styles[i], "property/atom") == 0) lost = ids[i];
  if (lost.empty()) return;
  // a fix property/atom that no restart entry filled: the state defined anew, under another ID
  std::string fresh;
  for (const Fix *fix : fixes_by_style(modify, "property/atom"))
    if (!fix->restart_reset) {
      fresh = fix->id;
      break;
    }
  if (fresh.empty()) return;
  lmp->error->all(FLERR,
                  "{}: the restart file holds the per-atom values of fix property/atom '{}', "
                  "which no fix of that ID took back, while fix {} defines per-atom properties "
                  "anew, starting from 0: the densities and velocity estimates of the restart "
                  "would be lost. After read_restart, define the SPH state with the ID it had: "
                  "'fix {} all property/atom d_rho d_drho d2_vest 3'",
                  caller, lost, fresh, lost);
}

std::vector<std::string> DMP::restart_global_ids(LAMMPS *lmp, const char *style)
{
  std::vector<std::string> out;
  Modify *modify = lmp->modify;
  const int n = modify->nfix_restart_global;
  if (n <= 0) return out;
  char **ids = RestartLists::ids(modify, false);
  char **styles = RestartLists::styles(modify, false);
  for (int i = 0; i < n; i++)
    if (strcmp(styles[i], style) == 0) out.emplace_back(ids[i]);
  return out;
}

void DMP::check_restart_ids(LAMMPS *lmp, Fix *self, std::vector<std::string> &ids, const char *what)
{
  if (ids.empty()) return;
  const std::vector<Fix *> same_style = fixes_by_style(lmp->modify, self->style);
  for (const std::string &id : ids) {
    bool found = false;
    for (const Fix *fix : same_style) found = found || (id == fix->id);
    if (!found)
      lmp->error->all(FLERR,
                      "fix {} {}: the restart file holds the state of fix {} ({}: {}), but "
                      "this input defines no fix {} {}, so it would be lost; after read_restart "
                      "define the fix again with its old ID, 'fix {} GROUP {} ...'",
                      self->id, self->style, id, self->style, what, id, self->style, id,
                      self->style);
  }
  ids.clear();
}
