"""run_style respa with the springs on the inner level (fix dmp/sph, fix dmp/contract and the
pair styles under respa; inputs/valve.in -var respa N): conservation, no penetration, the same
valve result as Verlet within the scheme's error, and the same run on 1 and 2 ranks."""
import os
import re

import numpy as np

from dmpvalve import lmp
import pytest

from analysis.valve_plots import read_series
from conftest import run_lmp, summary
from dmpvalve.paths import VALIDATION_DECKS as DECKS
from dmpvalve.paths import VALVE_DECK as DECK
from geometry import rules
from analysis.dumps import read_frames
from analysis.validate import last_frame_by_site


def test_respa_conserves_the_momentum_of_fluid_plus_free_body(plugin_built, tmp_path):
    """fsi_box, no forcing: 4 bond sub-steps per step of 4e-6 s (4x the Verlet step of the deck);
    every level's forces are pairwise, so the total momentum stays to round-off."""
    s = summary(run_lmp(os.path.join(DECKS, "fsi_box.in"),
                        dict(g=0, respa=4, dt=4e-6, steps=1000, out=tmp_path)).stdout, "FSI_BOX")
    assert s["steps"] == 1000
    assert s["momentum_drift"] < 1e-13, s
    assert s["crossed_max"] == 0


def test_respa_keeps_the_driven_fluid_out_of_the_body(plugin_built, tmp_path):
    """The 12-6 repulsion sits on the outer level with the SPH forces: at 4x the Verlet step the
    fluid pressed against the anchored body (about 600 Pa) still never enters it."""
    s = summary(run_lmp(os.path.join(DECKS, "fsi_box.in"),
                        dict(g=200, respa=4, dt=4e-6, steps=2000, every=100, out=tmp_path)).stdout,
                "FSI_BOX")
    assert s["frames"] == 21
    assert s["crossed_max"] == 0, s


# the density rule (at its default step) of the half cycles below
HALF_CYCLE_DENSITY = "predict"


@pytest.fixture(scope="module")
def half_cycles(plugin_built, tiny_geometry, tiny_scene, tmp_path_factory):
    """The first half of a compressed cycle (period 1.2 s: the leaflets keep the paper's
    damping per length and need the time to open) at Table 1's force, with Verlet and with 4
    spring sub-steps per step. The flow alone (eps = 1e-16): with the sticky particles'
    attraction on, the agglomerates that form in the flow make the two runs differ by chance
    as much as by scheme (the largest opening by 20% at eps = 1e-6, 8% without). The baseline
    copy of the pair loop, so that the runs are the same on every x86-64 CPU: at 5 times the
    calibrated force this case is chaotic, and round-off alone (the AVX-512 copy's fused
    multiply-adds against the baseline's) moves respa 4's valve 2 by 13.5% of its opening
    (RMS) and Verlet's by 3.8% (measured 15 Dec 2026). At density predict, 0.0625 h/c0, the
    step the tolerances below were measured at: Verlet's springs at omega dt 0.33. At the
    deck's default since (ab2, 0.125: omega dt 0.66, as at small before) the sub-stepped runs
    part from Verlet by 12% of the opening (valve 2, RMS) and 16% in the median speed (24 Dec
    2026), Verlet's own spring error at twice the step."""
    out = {}
    for name, respa, subcycle in (("verlet", 1, "lsm"), ("respa", 4, "respa"), ("lsm", 4, "lsm")):
        d = tmp_path_factory.mktemp(name)
        run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.45, period=1.2,
                           F=tiny_scene.F_table1, respa=respa, subcycle=subcycle, eps=1e-16,
                           out=d, nframes=1, simd="baseline", density=HALF_CYCLE_DENSITY))
        out[name] = (d, read_series(str(d)))
    return out


@pytest.mark.parametrize("scheme", ["respa", "lsm"])
def test_respa_valve_follows_verlet(half_cycles, tiny_scene, scheme):
    """4 spring sub-steps under run_style respa and under fix dmp/lsm (the deck's default
    way). Valve 2 opens and valve 1 stays as with Verlet: each gap series within 10% of the
    opening (RMS over the run; measured 7.9% and 8.9%), the largest opening within 20%
    (13%), the median of the largest-speed series within 10% (3.2%); each takes the step the
    deck's rule gives it. Not the peak speed, one particle's extreme: two respa runs that
    differ only in round-off (-var respa_inner all and auto) already differ in it by 13%,
    and in the gaps by 5-6.5% RMS, which bounds what this comparison can resolve."""
    (d1, a), (d4, b) = half_cycles["verlet"], half_cycles[scheme]
    excursion = np.max(np.abs(a["gap2"] - a["gap2"][0]))
    assert excursion > 0.2e-3  # the valve does open, so the comparison means something
    for g in ("gap1", "gap2"):
        diff = np.interp(a["time"], b["time"], b[g]) - a[g]
        assert np.sqrt(np.mean(diff ** 2)) < 0.1 * excursion, (g, diff)
    assert abs(b["gap2"].max() - a["gap2"].max()) < 0.2 * excursion
    assert abs(np.median(b["vmax"]) - np.median(a["vmax"])) < 0.1 * np.median(a["vmax"])
    rec = [dict(ln.split() for ln in open(os.path.join(d, "valve_run.txt"))) for d in (d1, d4)]
    # each takes the deck's rule for its respa (at tiny both are the fluid's acoustic step:
    # the scaled springs are softer than that, doc/scaling.md)
    cfl = rules.default_step("tiny", HALF_CYCLE_DENSITY, lmp.deck_defaults(DECK)["cfl"])[1]
    for r, respa in zip(rec, (1, 4)):
        assert r["respa"] == str(respa)
        assert float(r["dt"]) == pytest.approx(tiny_scene.step(respa=respa, cfl=cfl)["dt"],
                                               rel=1e-12)
    assert rec[1]["subcycle"] == scheme
    assert len(a["time"]) == len(b["time"])


@pytest.mark.parametrize("subcycle", ["respa", "lsm"])
def test_respa_same_run_on_1_and_2_ranks(plugin_built, tiny_geometry, tiny_scene, tmp_path,
                                         subcycle):
    """The tiny valve, 4 spring sub-steps under run_style respa and under fix dmp/lsm: the
    2-rank run equals the 1-rank run within round-off."""
    dumps = []
    for nprocs in (1, 2):
        out = tmp_path / f"np{nprocs}"
        out.mkdir()
        run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.01, period=0.3,
                           F=tiny_scene.F_table1, respa=4, subcycle=subcycle, out=out,
                           nframes=1, dumpfmt="%.17g"),
                nprocs=nprocs)
        dumps.append(read_frames(out / "valve.dump")[-1][2])
    a, b = dumps
    for key in ("x", "y", "vx", "vy"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key


@pytest.mark.parametrize("newton", ["on", "off"])
def test_respa_same_on_1_and_2_ranks_newton_on_and_off(plugin_built, tmp_path, newton):
    """fsi_box under respa 4 with newton on and off: momentum kept and the 2-rank run equal
    to the 1-rank run within round-off (ghost forces of both levels reach their owners)."""
    wrap = tmp_path / "in.wrap"
    wrap.write_text(f"newton {newton}\ninclude {DECKS}/fsi_box.in\n")
    runs = []
    for nprocs in (1, 2):
        out = tmp_path / f"np{nprocs}"
        out.mkdir()
        s = summary(run_lmp(str(wrap), dict(g=0, respa=4, dt=4e-6, steps=200, every=200,
                                            out=out), nprocs=nprocs).stdout, "FSI_BOX")
        assert s["momentum_drift"] < 1e-13, s
        # create_atoms numbers atoms by rank, so the runs are matched by the lattice site
        # each atom starts on
        runs.append(last_frame_by_site(str(out / "fsi_box_g0.dump"), 1e-4))
    a, b = runs
    for key in ("x", "y"):
        assert np.max(np.abs(a[key] - b[key])) < 1e-12 * np.max(np.abs(a[key])), key


def test_respa_inner_group_follows_every_fluid_kick_to_round_off(plugin_built, tiny_geometry,
                                                                  tiny_scene, tmp_path):
    """fix dmp/sph 'inner sticky' (the deck's default under respa): the fluid that feels no
    inner-level force takes no inner kicks and drifts the outer step at once. Against every
    fluid particle kicked on every level (-var respa_inner all), 0.02 s of the tiny valve at
    Table 1's force (square waveform, 1600 steps of respa 4): the same run to round-off
    (measured 2e-11 dx in x, 2e-11 of the largest speed in v)."""
    dumps = {}
    for mode in ("all", "auto"):
        out = tmp_path / mode
        out.mkdir()
        res = run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.02, period=0.04,
                                 waveform="square", F=tiny_scene.F_table1, respa=4,
                                 subcycle="respa", respa_inner=mode, out=out, nframes=1,
                                 dumpfmt="%.17g"))
        dumps[mode] = read_frames(out / "valve.dump")[-1][2]
        rec = dict(ln.split() for ln in open(out / "valve_run.txt"))
        assert rec["respa_inner"] == ("sticky" if mode == "auto" else "all"), res.stdout[-1000:]
    a, b = dumps["all"], dumps["auto"]
    for key, scale in (("x", tiny_scene.dx), ("y", tiny_scene.dx), ("vx", None), ("vy", None)):
        scale = scale or np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key
    assert np.max(np.abs(a["vx"])) > 0.01      # the flow moved: the comparison means something


def test_respa_inner_group_that_misses_an_inner_force_stops(plugin_built, tiny_scene_close,
                                                             tmp_path):
    """The sticky particles feel dmp/lj42 on respa's inner level (started 2 dx apart, they
    attract at once); an inner group without them would let them miss those kicks: the
    fix's check stops the run and names the atom, the group and the level."""
    res = run_lmp(DECK, dict(geom=tiny_scene_close.folder, preset="tiny", time=0.005,
                             eps=1e-5 * tiny_scene_close.eps_scale, respa=4, subcycle="respa",
                             respa_inner="no_inner", out=tmp_path, nframes=1), check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert re.search(r"fix sph dmp/sph: atom \d+ \(type 2\) is not in the inner group "
                     r"'no_inner' but feels a force of \S+ on run_style respa level 1 of 2", out), \
        out[-2000:]
