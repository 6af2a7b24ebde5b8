"""The plugin in the two LAMMPS versions we support, run side by side: Debian's lmp
(29 Sep 2021, PYTHON only: direct registration) and LAMMPS 4 Feb 2025 (PYTHON and PLUGIN:
'plugin load', the python loader route and the plain plugin route, and auto-load from
LAMMPS_PLUGIN_PATH), each with the plugin built against its own headers. The validation
decks and a short valve run give the same results in both, on 1 and 2 ranks.

Runs in `make test-python-2025` (DMPVALVE_LMP is LAMMPS 2025's lmp); in the Debian pass it
is skipped, since the same comparison runs there."""
import os

import numpy as np
import pytest

from dmpvalve.paths import LMP_2025
from conftest import ON_DEBIAN_LMP, PLUGIN, PLUGIN_2025, ROOT, run_lmp, summary
from analysis.dumps import read_frames

DECKS = os.path.join(ROOT, "inputs", "validation")
DEBIAN = dict(lmp="lmp", plugin=os.path.join(ROOT, "build", "dmpvalveplugin.so"))
NEW = dict(lmp=LMP_2025, plugin=PLUGIN_2025)

pytestmark = [
    pytest.mark.skipif(ON_DEBIAN_LMP, reason="runs in make test-python-2025"),
    pytest.mark.skipif(not (os.path.isfile(LMP_2025) and os.path.isfile(PLUGIN_2025)),
                       reason="LAMMPS 2025 or build-2025 missing (make build-2025)"),
]

# (deck, variables, summary tag): every validation deck, at its cheapest setting
CASES = [
    ("poiseuille", dict(res=10), "POISEUILLE"),
    ("couette", dict(res=10), "COUETTE"),
    ("hydrostatic", dict(res=10), "HYDROSTATIC"),
    ("periodic_box", dict(steps=400), "PERIODIC_BOX"),
    ("fsi_couette", dict(res=10), "FSI_COUETTE"),
    ("lsm_cantilever", dict(), "LSM_CANTILEVER"),
    ("fsi_box", dict(steps=1000), "FSI_BOX"),
]
# the cantilever is stock LAMMPS (bonds, fix viscous): the versions compared, no loader
NO_PLUGIN = {"lsm_cantilever"}
ROUTES = {
    # the default route: in LAMMPS 2025 (PYTHON and PLUGIN) the loader answers 'plugin'
    "python": (dict(), "Loading plugin: SPH: Lucy kernel"),
    "plugin": (dict(dmp_loader="plugin"), "Loading plugin: SPH: Lucy kernel"),
}


@pytest.fixture(scope="module")
def debian_summaries(tmp_path_factory):
    """Each deck's summary line from Debian's lmp, on 1 and 2 ranks."""
    out = {}
    for deck, var, tag in CASES:
        for n in (1, 2):
            d = tmp_path_factory.mktemp(f"debian_{deck}_np{n}")
            res = run_lmp(os.path.join(DECKS, f"{deck}.in"), dict(var, out=d), nprocs=n,
                          **DEBIAN)
            assert deck in NO_PLUGIN or "direct registration" in res.stdout
            out[deck, n] = summary(res.stdout, tag)
    return out


DECK_RUNS = [pytest.param(c, route, n, id=f"{c[0]}-{route}-np{n}")
             for c in CASES for route in sorted(ROUTES) for n in (1, 2)
             if not (c[0] in NO_PLUGIN and route != "python")]


@pytest.mark.parametrize("case,route,nprocs", DECK_RUNS)
def test_validation_deck_same_in_both_versions(debian_summaries, tmp_path, case, route,
                                               nprocs):
    """The summary line (errors against the analytic solutions, conservation, crossings) is
    the same, digit for digit, as Debian's lmp on as many ranks: both versions do the same
    arithmetic in the same order (the trajectories are bit-identical, see below)."""
    deck, var, tag = case
    extra, loaded = ROUTES[route]
    res = run_lmp(os.path.join(DECKS, f"{deck}.in"), dict(var, out=tmp_path, **extra),
                  nprocs=nprocs, **NEW)
    assert (deck in NO_PLUGIN) or loaded in res.stdout
    assert summary(res.stdout, tag) == debian_summaries[deck, nprocs]


def _valve(tmp_path, name, tiny_geometry, nprocs, host, env=None, **var):
    out = tmp_path / name
    out.mkdir()
    res = run_lmp(os.path.join(ROOT, "inputs", "valve.in"),
                  dict(geom=tiny_geometry, preset="tiny", time=0.003, period=0.6, nframes=2,
                       dumpfmt="%.17g", out=out, **dict(dict(respa=4), **var)),
                  nprocs=nprocs, env=env, **host)
    frames = read_frames(out / "valve.dump")
    return res, frames[-1][2]


def _diff(a, b):
    assert np.array_equal(a["id"], b["id"])
    return {f: float(np.max(np.abs(a[f] - b[f])) / max(np.max(np.abs(a[f])), 1e-300))
            for f in ("x", "y", "vx", "vy")}


@pytest.mark.parametrize("subcycle", ["lsm", "respa"])
@pytest.mark.parametrize("nprocs", [1, 2])
def test_valve_same_in_both_versions(plugin_built, tiny_geometry, tmp_path, nprocs, subcycle):
    """224 steps of the tiny valve (fluid, leaflets, sticky particles, contraction, 4 spring
    sub-steps, which the tiny preset's default, Verlet, would not exercise; under fix dmp/lsm
    and under run_style respa):
    LAMMPS 2025 through both routes against Debian's lmp on as many ranks. The plugin does
    the same operations in the same order in both, and so does LAMMPS around it (neighbour
    lists, communication, bonds, fix viscous, respa): the states are identical, bit for bit,
    as 17-digit dumps (measured over 1490 steps too)."""
    _, ref = _valve(tmp_path, "debian", tiny_geometry, nprocs, DEBIAN, subcycle=subcycle)
    for route, (extra, loaded) in ROUTES.items():
        res, new = _valve(tmp_path, f"{route}_np{nprocs}", tiny_geometry, nprocs, NEW,
                          subcycle=subcycle, **extra)
        assert loaded in res.stdout
        d = _diff(ref, new)
        assert max(d.values()) == 0.0, (route, nprocs, d)


@pytest.mark.parametrize("loader", ["python", "plugin"])
def test_auto_loaded_from_lammps_plugin_path(plugin_built, tiny_geometry, tmp_path, loader):
    """LAMMPS 2025 loads build-2025/dmpvalveplugin.so itself at start-up from
    LAMMPS_PLUGIN_PATH; the deck's loader then has nothing to do, on either route."""
    env = {"LAMMPS_PLUGIN_PATH": os.path.dirname(PLUGIN_2025)}
    res = run_lmp(os.path.join(DECKS, "poiseuille.in"),
                  dict(res=10, out=tmp_path, dmp_loader=loader), env=env, **NEW)
    assert f"Loaded 1 plugins from {os.path.dirname(PLUGIN_2025)}" in res.stdout
    if loader == "python":
        assert "dmpvalve: styles already loaded" in res.stdout
    # the deck's own 'plugin load' (plugin route) is ignored: the styles stay the auto-loaded
    # ones, and nothing is registered twice
    assert "Loading plugin: SPH: Lucy kernel" not in res.stdout
    assert "POISEUILLE res=10" in res.stdout


def test_plugin_of_the_other_version_is_refused(plugin_built, tmp_path):
    """Each version's plugin in the other LAMMPS: a clear error, never a crash or a run."""
    deck = os.path.join(DECKS, "poiseuille.in")
    old_in_new = run_lmp(deck, dict(res=10, out=tmp_path), lmp=LMP_2025,
                         plugin=DEBIAN["plugin"], check=False)
    assert old_in_new.returncode != 0
    assert "ERROR: dmpvalve loader: cannot open" in old_in_new.stdout
    assert "undefined symbol" in old_in_new.stdout
    assert "POISEUILLE" not in old_in_new.stdout
    # the plain plugin route: LAMMPS logs the failed open, the deck stops before any style
    plain = run_lmp(deck, dict(res=10, out=tmp_path, dmp_loader="plugin"), lmp=LMP_2025,
                    plugin=DEBIAN["plugin"], check=False)
    assert plain.returncode != 0
    assert "undefined symbol" in plain.stdout
    assert "if LAMMPS stops here with an is_available() error, it did not" in plain.stdout
    assert "Unrecognized pair style" not in plain.stdout
    assert "POISEUILLE" not in old_in_new.stdout
    new_in_old = run_lmp(deck, dict(res=10, out=tmp_path), lmp="lmp", plugin=PLUGIN_2025,
                         check=False)
    assert new_in_old.returncode != 0
    assert "ERROR: dmpvalve loader: cannot open" in new_in_old.stdout
    assert "POISEUILLE" not in new_in_old.stdout


def test_suite_plugin_is_the_2025_build():
    """make test-python-2025 runs the whole suite with build-2025's plugin."""
    assert os.path.samefile(PLUGIN, PLUGIN_2025)
