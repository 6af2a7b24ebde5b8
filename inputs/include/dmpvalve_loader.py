"""Loads the dmpvalve plugin into the running LAMMPS (called by dmpvalve.in).

LAMMPS hands this function its own instance as a PyCapsule (input SELF).
The plugin is then loaded the best way this LAMMPS allows:
  1. nothing to do if the styles are there already (LAMMPS_PLUGIN_PATH
     auto-load in LAMMPS with the PLUGIN package, or a second include);
  2. where the PLUGIN package is installed, it answers "plugin" and the deck
     runs 'plugin load FILE', the standard route through lammpsplugin_init()
     (a command issued from inside this function would overwrite the input
     line that LAMMPS is substituting when it calls us);
  3. otherwise (Debian's lmp has no PLUGIN package) the library is opened with
     ctypes and dmpvalve_register() writes the styles into LAMMPS's style maps.
It returns "ok", "plugin" or "failed"; on failure it says why and what to do.
"""
import ctypes
import os


def _world_rank(lib, ptr):
    lib.lammps_extract_setting.restype = ctypes.c_int
    lib.lammps_extract_setting.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    return lib.lammps_extract_setting(ptr, b"world_rank")


def _has_style(lib, ptr, category, name):
    lib.lammps_has_style.restype = ctypes.c_int
    lib.lammps_has_style.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
    return bool(lib.lammps_has_style(ptr, category.encode(), name.encode()))


def dmp_load(capsule, plugin):
    get = ctypes.pythonapi.PyCapsule_GetPointer
    get.restype = ctypes.c_void_p
    get.argtypes = [ctypes.py_object, ctypes.c_char_p]
    ptr = get(capsule, None)
    lib = ctypes.CDLL(None)  # the LAMMPS library already in this process
    rank0 = _world_rank(lib, ptr) == 0

    def say(msg):
        if rank0:
            print(msg, flush=True)

    def fail(msg):
        say("ERROR: dmpvalve loader: " + msg)
        return "failed"

    if _has_style(lib, ptr, "pair", "dmp/sph"):
        say("dmpvalve: styles already loaded")
        return "ok"
    if not os.path.isfile(plugin):
        return fail(f"plugin library '{plugin}' not found; build it with 'make build' in the "
                    "dmpvalve folder, or pass -var dmp_plugin /path/to/dmpvalveplugin.so "
                    "(and -var dmp_root /path/to/dmpvalve when running from elsewhere)")
    path = os.path.abspath(plugin)

    # opened here on either route: a library built for another LAMMPS fails
    # here with its undefined symbol, where 'plugin load' would only log it
    try:
        so = ctypes.CDLL(path)
    except OSError as exc:
        return fail(f"cannot open '{path}': {exc}; rebuild it against this LAMMPS "
                    "(make clean build, or cmake -DLAMMPS_SOURCE_DIR=<its source tree>)")
    try:
        register = so.dmpvalve_register
    except AttributeError:
        return fail(f"'{path}' is not the dmpvalve plugin (no dmpvalve_register)")

    lib.lammps_config_has_package.restype = ctypes.c_int
    lib.lammps_config_has_package.argtypes = [ctypes.c_char_p]
    if lib.lammps_config_has_package(b"PLUGIN"):
        # the deck runs 'plugin load' itself: a command issued from here
        # would overwrite the input line LAMMPS is substituting right now
        say(f"dmpvalve: this LAMMPS has the PLUGIN package: plugin load {path}")
        return "plugin"
    so.dmpvalve_lammps_version.restype = ctypes.c_char_p
    so.dmpvalve_version.restype = ctypes.c_char_p
    register.restype = ctypes.c_int
    register.argtypes = [ctypes.c_void_p]
    # checks the LAMMPS version itself: stops on a mismatch (LAMMPS 2021), or
    # answers -1 after LAMMPS printed its error (LAMMPS with exceptions)
    if register(ptr) < 0:
        return fail(f"'{path}' refused this LAMMPS (see the ERROR above)")
    route = (f"direct registration, dmpvalve {so.dmpvalve_version().decode()} built for "
             f"LAMMPS '{so.dmpvalve_lammps_version().decode()}'")

    if not _has_style(lib, ptr, "pair", "dmp/sph"):
        return fail(f"'{path}' was loaded ({route}) but pair_style dmp/sph is still unknown; "
                    "see the LAMMPS output above")
    say(f"dmpvalve: loaded {path} ({route})")
    return "ok"
