"""Only what a scene needs (doc/performance.md): leaving out the pair work between particles
that never move changes no result, and neither does how the MPI domains are cut."""
import os

import numpy as np
import pytest

from analysis.validate import read_dump_frames
from conftest import ROOT, run_lmp

DECK = os.path.join(ROOT, "inputs", "valve.in")


def _last_frame(out):
    return read_dump_frames(os.path.join(out, "valve.dump"))[-1][2]


def _run(tiny_geometry, out, nprocs=1, **extra):
    os.makedirs(out, exist_ok=True)
    run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.004, period=0.3, F=0.064,
                       out=out, nframes=1, dumpfmt="%.17g", **extra), nprocs=nprocs)
    return _last_frame(out)


def test_excluding_fixed_pairs_changes_nothing(plugin_built, tiny_geometry, tmp_path):
    """Types 3 (fixed wall) and 6 (anchors) are never integrated and the fixed wall's density
    comes from the fluid: their mutual forces do not enter the trajectory, bit for bit."""
    a = _run(tiny_geometry, tmp_path / "yes", exclude="yes")
    b = _run(tiny_geometry, tmp_path / "no", exclude="no")
    moving = np.isin(a["type"], (1, 2, 4, 5))
    for key in ("x", "y", "vx", "vy"):
        assert np.array_equal(a[key][moving], b[key][moving]), key


@pytest.mark.parametrize("balance", ["static", "dynamic"])
def test_load_balance_gives_the_same_run(plugin_built, tiny_geometry, tmp_path, balance):
    a = _run(tiny_geometry, tmp_path / "np1")
    b = _run(tiny_geometry, tmp_path / f"np2-{balance}", nprocs=2, balance=balance)
    for key in ("x", "y", "vx", "vy"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key
