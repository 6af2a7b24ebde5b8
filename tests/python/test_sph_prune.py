"""The pruned neighbour list of dmp/sph (`pair_style dmp/sph ... prune FRACTION|no`): LAMMPS's
half list cut to the pairs within h + FRACTION h, pruned again when LAMMPS rebuilds its list or
an atom has moved 0.45 of that margin. It leaves out only pairs that cannot interact before the
next prune, in LAMMPS's order, so the trajectory is bit for bit that of the full list: on the
SPH box of sph_box.py with mirror walls (newton on) and with plain walls and per-type
viscosities (newton off), on 1 and 2 ranks, at the default margin and at a margin so small
that the list is pruned again every few steps. compute pair dmp/sph counts the prunes and the
pairs kept, so the test would fail if the pruned list were never used."""
import numpy as np
import pytest

from analysis.dumps import read_dump
from conftest import run_lmp, summary
from test_sph_simd import BOXES

STEPS = 300
DUMP = ("write_dump all custom {path} id x y vx vy fx fy d_rho d_drho modify sort id "
        "format float %.17g\n")
STATS = ("compute pst all pair dmp/sph\nthermo_style custom step c_pst[1] c_pst[2] c_pst[3] "
         "c_pst[4]\n"
         f"thermo {STEPS}\n")


def _run(tmp_path, box, noslip, prune, nprocs):
    name = f"prune_{prune}_np{nprocs}"
    deck, dump = tmp_path / f"{name}.in", tmp_path / f"{name}.dump"
    deck.write_text(box + f"pair_style dmp/sph noslip {noslip} prune {prune}\n" + STATS +
                    f"run {STEPS}\n" + DUMP.format(path=dump) +
                    'print "PRUNE prunes=$(c_pst[1]) kept=$(c_pst[2]) listed=$(c_pst[3]) '
                    'paired=$(c_pst[4])"\n')
    res = run_lmp(str(deck), nprocs=nprocs, timeout=300)
    return read_dump(dump), summary(res.stdout, "PRUNE")


@pytest.fixture(scope="module", params=sorted(BOXES))
def runs(request, plugin_built, tmp_path_factory):
    box, noslip = BOXES[request.param]
    tmp = tmp_path_factory.mktemp(request.param)
    return {(prune, n): _run(tmp, box, noslip, prune, n)
            for prune in ("no", "0.04", "0.001") for n in (1, 2)}


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("prune", ["0.04", "0.001"])
def test_pruned_list_gives_the_full_lists_trajectory_bit_for_bit(runs, prune, nprocs):
    full, _ = runs[("no", nprocs)]
    pruned, _ = runs[(prune, nprocs)]
    assert np.array_equal(full["id"], pruned["id"])
    for col in ("x", "y", "vx", "vy", "fx", "fy", "d_rho", "d_drho"):
        assert np.array_equal(full[col], pruned[col]), col


@pytest.mark.parametrize("nprocs", [1, 2])
def test_pruned_list_is_used_and_pruned_again(runs, nprocs):
    _, off = runs[("no", nprocs)]
    _, default = runs[("0.04", nprocs)]
    _, tight = runs[("0.001", nprocs)]
    assert off["prunes"] == 0 and off["kept"] == 0
    # at 0.04 h the list keeps about 3/4 of LAMMPS's pairs (skin 0.2 h); pruned at the start
    assert default["prunes"] >= nprocs and 0.5 < default["kept"] / default["listed"] < 0.9
    # at 0.001 h an atom moves past 0.45 of the margin within a few steps: pruned again often
    assert tight["prunes"] > 10 * nprocs
    assert tight["kept"] <= default["kept"]


@pytest.mark.parametrize("value, expect", [
    ("1.5", "pair_style dmp/sph: prune 1.5 must be a fraction of h in (0, 1)"),
    ("-0.1", "pair_style dmp/sph: prune -0.1 must be a fraction of h in (0, 1)"),
    ("", "keyword 'prune' needs a value"),
])
def test_bad_prune_value_stops(plugin_built, tmp_path, value, expect):
    box, noslip = BOXES["mirror_uniform"]
    deck = tmp_path / "bad.in"
    deck.write_text(box + f"pair_style dmp/sph noslip {noslip} prune {value}\nrun 0\n")
    res = run_lmp(str(deck), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and expect in out, out[-2000:]
    assert "Loop time" not in out


def test_paired_particles_are_counted_and_warned_once(plugin_built, tmp_path):
    """Two SPH particles 0.01 h apart (above the set-up overlap check's 0.001 h) have paired:
    the prune counts them (compute pair dmp/sph, 4th value) and warns once per run, naming
    both atoms; the box without them counts none (the other tests' runs)."""
    from sph_box import FIXES, SETUP
    deck = tmp_path / "paired.in"
    deck.write_text(SETUP + "create_atoms 1 single 5.25e-5 5e-5 0.0 units box\n"
                    "set group all d_rho 1056\n" + FIXES + STATS.replace(f"thermo {STEPS}", "thermo 10")
                    + "run 20\n" + 'print "PAIRED n=$(c_pst[4])"\n')
    res = run_lmp(str(deck), timeout=120)
    assert summary(res.stdout, "PAIRED")["n"] == 1
    warnings = [ln for ln in res.stdout.splitlines() if "closer than 0.04 h" in ln]
    assert len(warnings) == 1 and "(atoms 1 and 401, 2.5e-06 apart)" in warnings[0], warnings


def test_box_without_pairs_counts_none(runs):
    _, default = runs[("0.04", 1)]
    assert default["paired"] == 0
