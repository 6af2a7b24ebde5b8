"""The four-pair loop of dmp/sph (the AVX2 and AVX-512 copies, 2D scenes with one h and mu,
steps without an energy or virial tally) gives the forces and density rates of eval_body, the
one-pair loop that every other case runs, to round-off.

Which loop runs is set by the step: on a step where LAMMPS asks for energy or virial (every
thermo step) the pair style takes eval_body, which tallies; on the others, in 2D with one h and
mu, the AVX2 and AVX-512 copies take the four-pair loop. So two runs of the same deck that
differ only in `thermo` (1: eval_body on every step; 1000: the four-pair loop between the first
and the last step) compare the two loops on the frames dumped in between. The box is the SPH
box of sph_box.py with its lattice shaken, so that the lists hold every number of neighbours
and some pairs come within the core (core 0.3): mirror walls with newton on, plain walls with
newton off (where a pair with a ghost is added on this side only), on 1 and 2 ranks. The baseline
copy has eval_body alone, so its two runs must agree bit for bit: the control that thermo
changes nothing else."""
import numpy as np
import pytest

from analysis.dumps import iter_frames
from conftest import run_lmp, summary
from sph_box import FIXES, SETUP
from test_sph_simd import FAST_PATHS, _max_rel

SHAKE = "displace_atoms fluid random 3e-5 3e-5 0 8123 units box\n"
DUMP_EVERY, STEPS = 4, 10
BOXES = {
    "mirror_newton_on": (SETUP + FIXES + SHAKE, "mirror"),
    "plain_newton_off": ("newton off\n" + SETUP.replace("noslip mirror", "noslip plain") + FIXES
                         + SHAKE, "plain"),
}
COLUMNS = ("x", "y", "vx", "vy", "fx", "fy", "d_rho", "d_drho")


def _run(tmp_path, box, noslip, path, thermo, nprocs=1):
    name = f"{path}_thermo{thermo}_np{nprocs}"
    deck, dump = tmp_path / f"{name}.in", tmp_path / f"{name}.dump"
    deck.write_text(
        box + f"pair_style dmp/sph noslip {noslip} core 0.3 simd {path}\n"
        "compute pst all pair dmp/sph\n"
        "thermo_style custom step pe c_pst[5]\n"
        f"thermo {thermo}\n"
        f"dump d all custom {DUMP_EVERY} {dump} id {' '.join(COLUMNS)}\n"
        "dump_modify d sort id format float %.17g\n"
        f"run {STEPS}\n"
        'print "LOOPS incore=$(c_pst[5])"\n')
    res = run_lmp(str(deck), nprocs=nprocs, timeout=300)
    frames = {h.step: cols for h, cols in iter_frames(dump)}
    return frames, summary(res.stdout, "LOOPS")


@pytest.fixture(scope="module", params=sorted(BOXES))
def box(request, plugin_built, tmp_path_factory):
    return BOXES[request.param], tmp_path_factory.mktemp(request.param)


def test_baseline_runs_agree_bit_for_bit(box):
    (deck, noslip), tmp = box
    ref, stats = _run(tmp, deck, noslip, "baseline", 1)
    other, _ = _run(tmp, deck, noslip, "baseline", 1000)
    assert stats["incore"] > 0, "no pair came within the core: the core's lanes went untested"
    assert sorted(ref) == sorted(other) == [0, 4, 8]
    for step in ref:
        for col in COLUMNS:
            assert np.array_equal(ref[step][col], other[step][col]), (step, col)


@pytest.mark.skipif(not FAST_PATHS, reason="this CPU has no AVX2/FMA: only the baseline loop runs")
@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("path", ["avx2", "avx512"])
def test_four_pair_loop_matches_eval_body(box, path, nprocs):
    if path not in FAST_PATHS:
        pytest.skip(f"this CPU cannot run simd {path}")
    (deck, noslip), tmp = box
    # on 2 ranks displace_atoms draws other displacements: each rank count has its reference
    ref, _ = _run(tmp, deck, noslip, path, 1, nprocs)
    fast, _ = _run(tmp, deck, noslip, path, 1000, nprocs)
    for step in (4, 8):
        assert np.array_equal(ref[step]["id"], fast[step]["id"])
        # the four-pair loop ran: its multiply-adds fall elsewhere than eval_body's
        assert any(not np.array_equal(ref[step][c], fast[step][c]) for c in ("fx", "fy", "d_drho"))
        for col in ("x", "y", "vx", "vy", "d_rho"):
            assert _max_rel(ref[step][col], fast[step][col]) < 1e-10, (step, col)
        for col in ("fx", "fy", "d_drho"):
            assert _max_rel(ref[step][col], fast[step][col]) < 1e-9, (step, col)
