"""An in-process LAMMPS (Debian's python3-lammps) with the dmpvalve styles registered."""
import ctypes

from lammps import lammps

from conftest import PLUGIN


def new_lammps():
    """A quiet LAMMPS instance with dmpvalve's styles, through dmpvalve_register()."""
    # the screen stays on: without LAMMPS exceptions an error exits the process, and its
    # message is then the only trace in the test log
    lmp = lammps(cmdargs=["-log", "none", "-nocite"])
    so = ctypes.CDLL(PLUGIN)
    so.dmpvalve_register.argtypes = [ctypes.c_void_p]
    so.dmpvalve_register(lmp.lmp)
    return lmp
