"""Only what a scene needs (doc/performance.md): leaving out the pair work between particles
that never move changes no result, and neither does how the MPI domains are cut."""
import os

import numpy as np
import pytest

from analysis.dumps import read_frames
from conftest import run_lmp
from dmpvalve.paths import VALVE_DECK as DECK


def _last_frame(out):
    return read_frames(os.path.join(out, "valve.dump"))[-1][2]


def _run(scene, out, nprocs=1, **extra):
    os.makedirs(out, exist_ok=True)
    run_lmp(DECK, dict(geom=scene.folder, preset="tiny", time=0.004, period=0.3,
                       F=scene.F_table1, out=out, nframes=1, dumpfmt="%.17g", **extra),
            nprocs=nprocs)
    return _last_frame(out)


def test_excluding_fixed_pairs_changes_nothing(plugin_built, tiny_scene, tmp_path):
    """The fixed wall and the anchors are never integrated and the fixed wall's density
    comes from the fluid: their mutual forces do not enter the trajectory, bit for bit."""
    a = _run(tiny_scene, tmp_path / "yes", exclude="yes")
    b = _run(tiny_scene, tmp_path / "no", exclude="no")
    moving = np.isin(a["type"], tiny_scene.types_of("fluid") + tiny_scene.types_of("moving_solid"))
    for key in ("x", "y", "vx", "vy"):
        assert np.array_equal(a[key][moving], b[key][moving]), key


@pytest.mark.parametrize("respa,subcycle", [(1, "lsm"), (4, "lsm"), (4, "respa")])
def test_enforce2d_on_the_bodies_only_changes_nothing(plugin_built, tiny_scene, tmp_path,
                                                      respa, subcycle):
    """fix dmp/sph moves the fluid in x and y only and no force has a z part, so keeping just
    the bodies in the plane (the deck's default) gives the run of enforce2d on every atom,
    bit for bit, under Verlet, with fix dmp/lsm's sub-steps and under respa; every atom
    stays at z = 0 and v_z = 0."""
    a = _run(tiny_scene, tmp_path / "bodies", respa=respa, subcycle=subcycle,
             enforce2d="bodies", eps="6.4e-5")
    b = _run(tiny_scene, tmp_path / "all", respa=respa, subcycle=subcycle, enforce2d="all",
             eps="6.4e-5")
    for key in ("x", "y", "vx", "vy"):
        assert np.array_equal(a[key], b[key]), key
    assert not np.array_equal(a["vx"], 0 * a["vx"])      # the flow did move
    assert not np.any(a["z"]) and not np.any(a["vz"])


@pytest.mark.parametrize("balance", ["static", "dynamic"])
def test_load_balance_gives_the_same_run(plugin_built, tiny_scene, tmp_path, balance):
    a = _run(tiny_scene, tmp_path / "np1")
    b = _run(tiny_scene, tmp_path / f"np2-{balance}", nprocs=2, balance=balance)
    for key in ("x", "y", "vx", "vy"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key
