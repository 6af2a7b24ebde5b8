"""Shared fixtures of the pytest suite: how to run lmp decks and read their summaries."""
import os
import re
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

# DMPVALVE_PLUGIN=path runs the suite against another build of the plugin, and
# DMPVALVE_LMP=path with another lmp (make test-2025: LAMMPS 4 Feb 2025 and the
# plugin built against it, build-2025/)
PLUGIN = os.environ.get("DMPVALVE_PLUGIN", os.path.join(ROOT, "build", "dmpvalveplugin.so"))
LMP = os.environ.get("DMPVALVE_LMP", "lmp")
CACHE = os.environ.get("DMPVALVE_CACHE", os.path.expanduser("~/.cache/dmpvalve"))
PEER_LMP = os.path.join(CACHE, "lammps-peer", "lmp")
# the second host LAMMPS (scripts/build_lammps_2025.sh) and the plugin built for it
LMP_2025 = os.path.join(CACHE, "lammps-2025-build", "lmp")
PLUGIN_2025 = os.path.join(ROOT, "build-2025", "dmpvalveplugin.so")
# True when the suite runs against the default hosts (Debian's lmp, build/)
ON_DEBIAN_LMP = "DMPVALVE_LMP" not in os.environ


def mpi_env():
    env = dict(os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    env["OMP_NUM_THREADS"] = "1"
    return env


def run_lmp(deck, variables=None, nprocs=1, lmp=None, cwd=ROOT, check=True, timeout=900,
            plugin=None, env=None):
    """Runs `lmp -in deck -var k v ...` (under mpirun when nprocs > 1); returns the result.
    lmp and plugin default to the suite's (DMPVALVE_LMP, DMPVALVE_PLUGIN); env adds
    environment variables."""
    cmd = [lmp or LMP, "-in", deck, "-log", "none", "-var", "dmp_root", ROOT]
    variables = dict(variables or {})
    # lmp takes the first -var of a name: the test's own dmp_plugin comes before the suite's
    if plugin is None and "DMPVALVE_PLUGIN" in os.environ:
        plugin = PLUGIN
    if plugin is not None:
        variables.setdefault("dmp_plugin", plugin)
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    if nprocs > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(nprocs)] + cmd
    full_env = mpi_env()
    full_env.update(env or {})
    res = subprocess.run(cmd, cwd=cwd, env=full_env, capture_output=True, text=True,
                         timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({res.returncode}):\n"
                             f"{res.stdout[-3000:]}\n{res.stderr[-2000:]}")
    return res


def summary(stdout, tag):
    """The deck's summary line 'TAG key=value ...' as a dict of floats (last one printed)."""
    lines = [ln for ln in stdout.splitlines() if ln.startswith(tag + " ")]
    assert lines, f"no '{tag}' summary line in the deck's output:\n{stdout[-2000:]}"
    out = {}
    for key, val in re.findall(r"(\w[\w.]*)=(\S+)", lines[-1]):
        try:
            out[key] = float(val)
        except ValueError:
            out[key] = val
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
    """The tiny valve scene (geometry/valve.py --preset tiny), generated once per session into
    a temporary folder; tests only read it."""
    out = tmp_path_factory.mktemp("tiny_geometry")
    subprocess.run([sys.executable, "-m", "geometry.valve", "--preset", "tiny", "--out", str(out),
                    "--no-png", "--quiet"], cwd=ROOT, check=True, capture_output=True)
    return out
