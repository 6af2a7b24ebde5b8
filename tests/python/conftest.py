"""Shared fixtures of the pytest suite: how to run lmp decks and read their summaries.

The runs go through dmpvalve.lmp, the one driver of the sweep, the cluster job and the
benchmarks; the names here (LMP, PLUGIN, run_lmp, mpi_env, summary, ...) are the suite's."""
import os
import shutil

import pytest

from dmpvalve.paths import BUILD_2025, ROOT
from dmpvalve import lmp as driver
from geometry import scene as scenes

# DMPVALVE_PLUGIN=path runs the suite against another build of the plugin, and
# DMPVALVE_LMP=path with another lmp (make test-2025: LAMMPS 4 Feb 2025 and the
# plugin built against it, build-2025/); dmpvalve.lmp reads the same variables
PLUGIN = os.environ.get("DMPVALVE_PLUGIN", driver.DEFAULT_PLUGIN)
LMP = driver.default_lmp()
# the plugin built for the second host LAMMPS (dmpvalve.paths.LMP_2025)
PLUGIN_2025 = os.path.join(BUILD_2025, "dmpvalveplugin.so")
# True when the suite runs against the default hosts (Debian's lmp, build/)
ON_DEBIAN_LMP = "DMPVALVE_LMP" not in os.environ

mpi_env = driver.mpi_env


def run_lmp(deck, variables=None, nprocs=1, lmp=None, cwd=ROOT, check=True, timeout=900,
            plugin=None, env=None):
    """Runs `lmp -in deck -var k v ...` (under mpirun when nprocs > 1); returns the result.
    lmp and plugin default to the suite's (DMPVALVE_LMP, DMPVALVE_PLUGIN); env adds
    environment variables; a failed run is an AssertionError with its output."""
    try:
        return driver.run(deck, variables, nprocs=nprocs, lmp=lmp, plugin=plugin, cwd=cwd,
                          check=check, timeout=timeout, env=env)
    except driver.LmpError as e:
        raise AssertionError(str(e)) from None


def summary(stdout, tag):
    """The deck's summary line 'TAG key=value ...' as a dict of floats (last one printed)."""
    out = driver.summary(stdout, tag)
    assert out is not None, f"no '{tag}' summary line in the deck's output:\n{stdout[-2000:]}"
    return out


@pytest.fixture(scope="session")
def plugin_built():
    if not os.path.isfile(PLUGIN):
        pytest.fail(f"{PLUGIN} is missing: run 'make build' first")
    if shutil.which(LMP) is None:
        pytest.fail(f"{LMP} not found: run 'make setup' (Debian's lmp), or "
                    "'make host-2025' for DMPVALVE_LMP's LAMMPS 2025")
    return PLUGIN


@pytest.fixture(scope="session")
def tiny_geometry(tmp_path_factory):
    """The tiny valve scene (geometry.valve --preset tiny), generated once per session into
    a temporary folder; tests only read it."""
    out = tmp_path_factory.mktemp("tiny_geometry")
    scenes.generate(out, "tiny", png=False)
    return out


@pytest.fixture(scope="session")
def tiny_scene(tiny_geometry):
    """The tiny scene as geometry.scene.load() gives it."""
    return scenes.load(tiny_geometry)


@pytest.fixture(scope="session")
def tiny_scene_close(tmp_path_factory):
    """The tiny scene with the sticky particles started 2 dx apart (sticky_spacing 2, the
    previous draw), inside the 4-2 reach: they clump at once, flow or not, which is what the
    tests of the 4-2 forces' stiffness and of eps ordering the sizes in a few ms need."""
    out = tmp_path_factory.mktemp("tiny_geometry_close")
    return scenes.generate(out, "tiny", png=False, overrides={"sticky_spacing": 2.0})
