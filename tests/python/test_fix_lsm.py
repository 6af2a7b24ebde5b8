"""fix dmp/lsm: LSM bodies under velocity Verlet with their springs sub-cycled
(doc/fix_dmp_lsm.md): one sub-step is fix nve bit for bit; N sub-steps carry a beam
beyond Verlet's stability limit with the continuum's deflection and frequency; pairwise
forces keep the momentum; the same run on 1, 2 and 4 ranks, newton on and off."""
import filecmp
import os

import numpy as np
import pytest

from analysis.dumps import read_frames
from dmpvalve.paths import VALIDATION_DECKS
from analysis.validate import last_frame_by_site
from conftest import run_lmp, summary

FSI_BOX = os.path.join(VALIDATION_DECKS, "fsi_box.in")
CANTILEVER = os.path.join(VALIDATION_DECKS, "lsm_cantilever.in")
DX = 1e-4    # fsi_box's lattice spacing


def test_one_substep_is_fix_nve_bit_for_bit(plugin_built, tmp_path):
    """The fluid driven against the damped, anchored body for 300 steps: fix dmp/lsm with
    its default single sub-step writes the same dump, byte for byte, as fix nve."""
    dumps = []
    for name, extra in (("nve", {}), ("lsm1", {"lsm": 1})):
        out = tmp_path / name
        out.mkdir()
        run_lmp(FSI_BOX, dict(g=200, steps=300, every=300, out=out, **extra))
        dumps.append(out / "fsi_box_g200.dump")
    assert filecmp.cmp(*dumps, shallow=False)


def test_substeps_carry_the_beam_beyond_verlets_limit(plugin_built, tmp_path):
    """The cantilever at an outer step of 3.2 (2/omega_max): fix nve loses the beam ("Bond
    atoms missing"; measured: stable up to 2.0, lost from 2.2), while 8 spring sub-steps
    give the static deflection within 0.5% and the first bending frequency within 0.1% of
    fix nve at the deck's step of 0.2 (measured 0.17% and 0.01%)."""
    ref = summary(run_lmp(CANTILEVER, dict(out=tmp_path)).stdout, "LSM_CANTILEVER")
    sub = summary(run_lmp(CANTILEVER, dict(out=tmp_path, lsm=8, dtfac=0.4)).stdout,
                  "LSM_CANTILEVER")
    assert sub["deflection"] == pytest.approx(ref["deflection"], rel=5e-3), (sub, ref)
    assert sub["omega"] == pytest.approx(ref["omega"], rel=1e-3), (sub, ref)
    lost = run_lmp(CANTILEVER, dict(out=tmp_path, dtfac=3.2), check=False)
    assert lost.returncode != 0 and "Bond atoms" in lost.stdout + lost.stderr


def test_substeps_conserve_the_momentum_of_fluid_plus_free_body(plugin_built, tmp_path):
    """fsi_box without forcing, 4 spring sub-steps per step of 4e-6 s (4x the deck's step):
    every force is pairwise, the slow ones taken as f - Fb, so the total momentum stays to
    round-off, and no fluid particle enters the body."""
    s = summary(run_lmp(FSI_BOX, dict(g=0, lsm=4, dt=4e-6, steps=1000, out=tmp_path)).stdout,
                "FSI_BOX")
    assert s["steps"] == 1000
    assert s["momentum_drift"] < 1e-13, s
    assert s["crossed_max"] == 0


def _final_by_start(dump):
    """Positions at the last frame, atoms ordered by their lattice site in the first frame
    (atom IDs differ between decompositions); with the box length for the periodic wrap."""
    last = last_frame_by_site(str(dump), DX)
    bounds = read_frames(str(dump))[-1].bounds
    return np.column_stack([last["x"], last["y"]]), bounds[:2, 1] - bounds[:2, 0]


@pytest.mark.parametrize("newton", ["on", "off"])
def test_same_run_on_1_2_4_ranks(plugin_built, tmp_path, newton):
    """The driven fluid against the body, 4 sub-steps per step of 4e-6 s, 500 steps: the
    sub-steps send the ghosts' positions and (newton on) take the ghosts' spring forces
    back, so every rank count ends within 1e-7 dx of one rank (measured 3e-9 dx; without
    the ghosts' positions between sub-steps 2 ranks are 6 dx away)."""
    runs = {}
    for nprocs in (1, 2, 4):
        out = tmp_path / f"np{nprocs}"
        out.mkdir()
        run_lmp(FSI_BOX, dict(g=200, lsm=4, dt=4e-6, steps=500, every=500, newton=newton,
                              out=out), nprocs=nprocs)
        runs[nprocs] = _final_by_start(out / "fsi_box_g200.dump")
    (ref, box) = runs[1]
    assert len(ref) == 900
    for nprocs in (2, 4):
        d = runs[nprocs][0] - ref
        d -= box * np.round(d / box)
        assert np.abs(d).max() < 1e-7 * DX, (nprocs, newton, np.abs(d).max() / DX)
