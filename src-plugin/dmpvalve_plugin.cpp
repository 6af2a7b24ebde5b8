/* ----------------------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS

   The plugin's entry points, kept apart from the styles:
   - lammpsplugin_init(): the standard entry of LAMMPS's PLUGIN package
     ("plugin load dmpvalveplugin.so", LAMMPS_PLUGIN_PATH auto-load);
   - dmpvalve_register(): direct registration for a LAMMPS without PLUGIN
     (Debian's lmp), called through the python command by
     inputs/include/dmpvalve_loader.py. It writes the same creators into
     Force::pair_map, Force::bond_map and Modify::fix_map that the PLUGIN
     package writes.
   Both refuse a LAMMPS other than the one whose headers built the plugin:
   class layouts differ between versions, so a mismatch would crash later.
------------------------------------------------------------------------- */

#include "lammpsplugin.h"
#include "library.h"

#include "error.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "version.h"

#include "bond_dmp_spring.h"
#include "fix_dmp_contract.h"
#include "fix_dmp_lsm.h"
#include "fix_dmp_sph.h"
#include "pair_dmp_fsi.h"
#include "pair_dmp_lj42.h"
#include "pair_dmp_sph.h"

#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

using namespace LAMMPS_NS;

#ifndef DMPVALVE_VERSION
#define DMPVALVE_VERSION "unknown"
#endif

namespace {

template <typename T> Pair *create_pair(LAMMPS *lmp)
{
  return new T(lmp);
}
template <typename T> Bond *create_bond(LAMMPS *lmp)
{
  return new T(lmp);
}
template <typename T> Fix *create_fix(LAMMPS *lmp, int narg, char **arg)
{
  return new T(lmp, narg, arg);
}

enum StyleKind { PAIR, BOND, FIX };

struct StyleEntry {
  StyleKind kind;
  const char *name;
  const char *info;
  Force::PairCreator pair;
  Force::BondCreator bond;
  Modify::FixCreator fix;
};

// The one list of what dmpvalve provides; both loaders read it.
const StyleEntry STYLES[] = {
    {PAIR, "dmp/sph", "SPH: Lucy kernel, Tait EOS, Morris viscosity, continuity",
     &create_pair<PairDMPSPH>, nullptr, nullptr},
    {PAIR, "dmp/fsi", "fluid-structure coupling: 12-6 repulsion and SPH-like no-slip viscosity",
     &create_pair<PairDMPFSI>, nullptr, nullptr},
    {PAIR, "dmp/lj42", "4-2 Lennard-Jones attraction between sticky particles",
     &create_pair<PairDMPLJ42>, nullptr, nullptr},
    {BOND, "dmp/spring", "harmonic spring with a dashpot on the bond's stretch rate", nullptr,
     &create_bond<BondDMPSpring>, nullptr},
    {FIX, "dmp/sph", "SPH velocity-Verlet integration with density and velocity estimate", nullptr,
     nullptr, &create_fix<FixDMPSPH>},
    {FIX, "dmp/contract", "pulsed contraction force on two flexible wall sections, alternating",
     nullptr, nullptr, &create_fix<FixDMPContract>},
    {FIX, "dmp/lsm", "velocity Verlet for LSM bodies, their springs (bonds) sub-cycled", nullptr,
     nullptr, &create_fix<FixDMPLSM>},
};

// LAMMPS_VERSION of the tree we were compiled against ("29 Sep 2021")
// against the running instance's version string.
void check_version(LAMMPS *lmp)
{
  // integer sizes (LAMMPS_SMALLBIG etc.) change every per-atom array layout
  const int sizes[3] = {lammps_extract_setting(lmp, "tagint"),
                        lammps_extract_setting(lmp, "bigint"),
                        lammps_extract_setting(lmp, "imageint")};
  if (sizes[0] != (int) sizeof(tagint) || sizes[1] != (int) sizeof(bigint) ||
      sizes[2] != (int) sizeof(imageint))
    lmp->error->all(FLERR,
                    "dmpvalve plugin was built for tagint/bigint/imageint of {}/{}/{} bytes, but "
                    "this LAMMPS uses {}/{}/{}; rebuild with 'cmake -DLAMMPS_SIZES=...' to match "
                    "(smallbig, bigbig or smallsmall)",
                    sizeof(tagint), sizeof(bigint), sizeof(imageint), sizes[0], sizes[1], sizes[2]);
  if (strcmp(lmp->version, LAMMPS_VERSION) == 0) return;
  const char *allow = getenv("DMPVALVE_ALLOW_VERSION_MISMATCH");
  const std::string msg = fmt::format(
      "dmpvalve plugin was built against LAMMPS '{}' but is loaded into LAMMPS '{}'; rebuild "
      "it with 'cmake -DLAMMPS_SOURCE_DIR=<source tree of this LAMMPS>' (see README)",
      LAMMPS_VERSION, lmp->version);
  if (allow && strcmp(allow, "1") == 0)
    lmp->error->warning(FLERR, msg + " [continuing: DMPVALVE_ALLOW_VERSION_MISMATCH=1]");
  else
    lmp->error->all(FLERR, msg + "; set DMPVALVE_ALLOW_VERSION_MISMATCH=1 to try anyway");
}

}    // namespace

extern "C" {

// standard PLUGIN package entry
void lammpsplugin_init(void *lmp_ptr, void *handle, void *regfunc)
{
  auto *lmp = (LAMMPS *) lmp_ptr;
  check_version(lmp);
  auto reg = (lammpsplugin_regfunc) regfunc;
  for (const auto &s : STYLES) {
    lammpsplugin_t plugin;
    plugin.version = LAMMPS_VERSION;
    plugin.style = (s.kind == PAIR) ? "pair" : (s.kind == BOND) ? "bond" : "fix";
    plugin.name = s.name;
    plugin.info = s.info;
    plugin.author = "dmpvalve developers";
    // pair and bond creators take the instance alone (factory1), fixes their arguments too
    if (s.kind == PAIR)
      plugin.creator.v1 = (lammpsplugin_factory1 *) s.pair;
    else if (s.kind == BOND)
      plugin.creator.v1 = (lammpsplugin_factory1 *) s.bond;
    else
      plugin.creator.v2 = (lammpsplugin_factory2 *) s.fix;
    plugin.handle = handle;
    (*reg)(&plugin, lmp);
  }
}

// direct entry for a LAMMPS without the PLUGIN package; returns the
// number of styles registered, or -1 where this LAMMPS is refused. The
// caller is C (ctypes): a LAMMPS error thrown as an exception (LAMMPS
// since 2022 always throws) must not unwind through it, so it is caught
// here; LAMMPS has printed its ERROR line by then.
int dmpvalve_register(void *lmp_ptr)
{
  auto *lmp = (LAMMPS *) lmp_ptr;
  try {
    check_version(lmp);
  } catch (std::exception &) {
    return -1;
  }
  int n = 0;
  for (const auto &s : STYLES) {
    if (s.kind == PAIR)
      (*lmp->force->pair_map)[s.name] = s.pair;
    else if (s.kind == BOND)
      (*lmp->force->bond_map)[s.name] = s.bond;
    else
      (*lmp->modify->fix_map)[s.name] = s.fix;
    n++;
  }
  return n;
}

// what the build recorded, for the loader's checks and messages
const char *dmpvalve_lammps_version()
{
  return LAMMPS_VERSION;
}
const char *dmpvalve_version()
{
  return DMPVALVE_VERSION;
}
}
