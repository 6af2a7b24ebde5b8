"""Hard cases (doc/valve.md, "Hard cases"): each either runs stably to a physical result or
stops with an error that names the cause and the fix; never a NaN carried on or lost atoms.

Two of them are in test_bad_input.py: a time step 2x beyond the springs' limit
(valve-dt-springs) and beyond the acoustic limit (fix-dt-acoustic), and particles placed on
top of each other or of a wall (sph-overlap, fsi-overlap)."""
import os
import re

import numpy as np
import pytest

from analysis import agglomerates
from analysis.valve_plots import escaped_fluid, read_series
from conftest import run_lmp, summary
from dmpvalve.paths import VALVE_DECK as DECK
from analysis.dumps import read_frames
from sph_box import FIXES, SETUP


def _finite_frames(out):
    frames = read_frames(os.path.join(out, "valve.dump"))
    for _, _, d in frames:
        for k in ("x", "y", "vx", "vy"):
            assert np.all(np.isfinite(d[k])), k
    return frames


def test_strongest_stickiness_of_the_paper(plugin_built, tiny_scene_close, tmp_path):
    """eps = 2e-5 J (paper-equivalent, x (dx/1e-4)^2 = 64 at the tiny preset), the sticky
    particles started 2 dx apart, inside the 4-2 reach (sticky_spacing 2): they clump within
    0.03 s at the 4-2 forces' stiffest, and the run stays stable (fix dmp/sph's checks pass)."""
    sc = tiny_scene_close
    res = run_lmp(DECK, dict(geom=sc.folder, preset="tiny", time=0.03,
                             eps=2e-5 * sc.eps_scale, out=tmp_path, nframes=3))
    s = summary(res.stdout, "VALVE")
    assert s["atoms"] == sc.counts["total"] and s["n_outside"] == 0
    frames = _finite_frames(tmp_path)
    rows, _, _, _ = agglomerates.analyse(os.path.join(tmp_path, "valve.dump"),
                                         **agglomerates.scene_options(sc, regions=False))
    assert rows[0]["mean_size"] == 1.0 and rows[-1]["mean_size"] > 2.0, rows[-1]
    assert len(frames) >= 3


def test_table1_force_square_waveform_pairs_fluid_without_the_core(plugin_built, tiny_scene,
                                                                   tmp_path):
    """The same case without dmp/sph's core (-var core no, the paper's SPH alone): fluid
    pressed into the pockets between the solids' particles merges in pairs (measured: the
    first at 0.031 s, 15 pairs closer than 0.1 dx at 0.1 s, 32 at 0.3 s), which the core of
    the case above prevents; dmp/sph counts and warns of them."""
    sc = tiny_scene
    res = run_lmp(DECK, dict(geom=sc.folder, preset="tiny", time=0.12, period=0.4,
                             F=sc.F_table1, waveform="square", out=tmp_path, nframes=2,
                             core="no"))
    s = summary(res.stdout, "VALVE")
    assert s["paired"] > 0 and s["in_core"] == 0, s
    assert "pair(s) of SPH particles closer than 0.04 h" in res.stdout


def test_table1_force_square_waveform_closes_valve_1(plugin_built, tiny_scene, tmp_path):
    """Table 1's F (0.064 N/m per tiny-preset particle, 2.3 x the default F_calib 0.44) as a
    square waveform, 0.3 s, the deck's mixed reading (dashpot leaflets): section 1 closes valve 1 by reverse pressure and opens valve 2; the
    leaflets never pass through each other, no fluid leaves. (5 x Table 1's F, which the
    previous, stiffer scene held, loses an atom at 0.11 s: the scaled walls keep the paper's
    bending, not its stretching stiffness, doc/valve.md "Hard cases".)"""
    sc = tiny_scene
    res = run_lmp(DECK, dict(geom=sc.folder, preset="tiny", time=0.3, period=0.4,
                             F=sc.F_table1, waveform="square", out=tmp_path, nframes=10))
    s = summary(res.stdout, "VALVE")
    assert s["atoms"] == sc.counts["total"]
    # the fluid pressed against the solids: with dmp/sph's core (the deck's default, 0.25 dx)
    # no two fluid particles have merged, while the core holds some pairs apart (measured:
    # 15 at 0.3 s); without it 32 pairs have merged by then (the test above)
    assert s["paired"] == 0 and s["in_core"] > 0, s
    series = read_series(str(tmp_path))
    dx = sc.dx
    gap0 = sc.meta["layout"]["gap"]                   # the tips' rest gap, centre to centre
    assert series["gap1"].min() < 0.8 * gap0           # valve 1 closes (measured: 0.69)
    assert series["gap1"].min() > 0.5 * dx             # ... its tips never through each other
    assert series["gap2"].max() > 1.5 * gap0           # valve 2 opens (measured: 2.50;
    #                                                    fix viscous leaflets: 1.63)
    frames = _finite_frames(tmp_path)
    # no fluid got through a wall (the unpushed section bulges outward under this force, so
    # the deck's fixed |y| bound n_outside is not the test here; measured over 0.4 s: it
    # reaches 32 where section 2 bulges 3.8 mm out, while escaped_fluid stays 0)
    assert all(escaped_fluid(f, dx, sc.Lx, sc.fluid_types, sc.solid_types) == 0 for f in frames)
    # the upper and lower leaflets of each valve stay apart everywhere
    bodies = sc.bodies
    ids = {name: np.arange(b["ids"][0], b["ids"][1] + 1) for name, b in bodies.items()
           if name.startswith("leaf_")}
    for _, _, d in frames:
        pos = dict(zip(d["id"], np.column_stack([d["x"], d["y"]])))
        for v in ("v1", "v2"):
            up = np.array([pos[i] for i in ids[f"leaf_{v}_up"]])
            lo = np.array([pos[i] for i in ids[f"leaf_{v}_lo"]])
            dmin = np.min(np.hypot(*(up[:, None, :] - lo[None, :, :]).transpose(2, 0, 1)))
            assert dmin > 0.5 * dx, (v, dmin)
            assert np.all(up[:, 1] > lo[:, 1].min())     # upper leaflet stays above


def test_restart_mid_cycle_continues_exactly(plugin_built, tiny_geometry, tiny_scene, tmp_path):
    """0.006 s straight against 0.003 s, write_restart, read_restart, on to 0.006 s (mid-way
    through the first contraction of a 0.01 s cycle): the same frames, the same contraction
    force at every thermo row, positions and velocities equal to round-off."""
    base = dict(geom=tiny_geometry, preset="tiny", period=0.01, dumpfmt="%.17g")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    run_lmp(DECK, dict(base, time=0.006, nframes=2, out=tmp_path / "a"))
    # the same frame interval in both pieces: nframes in proportion to time
    run_lmp(DECK, dict(base, time=0.003, nframes=1, out=tmp_path / "b", restart="yes"))
    assert os.path.isfile(tmp_path / "b" / "valve.restart")
    run_lmp(DECK, dict(base, time=0.006, nframes=2, out=tmp_path / "b", **{"continue": "yes"}))
    a = read_frames(tmp_path / "a" / "valve.dump")
    b = read_frames(tmp_path / "b" / "valve.dump")
    assert [f[0] for f in a] == [f[0] for f in b]     # the same frames, appended
    # not bit for bit, as LAMMPS restarts go: the continued run builds its neighbour lists
    # afresh (its pair sums run in another order), and its set-up forces see the solids'
    # end-of-step velocity where the straight run's saw the half-kicked one (the viscous
    # coupling and fix viscous depend on it). After 223 more steps of respa 4 (the default then)
    # that leaves 2e-7 dx in positions and about 1e-8 m/s in velocities (measured: vx
    # 8.3e-9 m/s, 1.5e-4 of the largest speed at 6 ms, 5.5e-5 m/s, and 2e-7 of the paper's
    # 0.04 m/s), far below anything physical. (With the sticky particles started inside the 4-2 reach, before
    # scene format 4, the largest speed was theirs, clumping at ~0.1 m/s.)
    dx, vscale = tiny_scene.dx, 0.04
    for key, scale, tol in (("x", dx, 2e-6), ("y", dx, 2e-6), ("vx", vscale, 1e-6),
                            ("vy", vscale, 1e-6)):
        ref = a[-1][2][key]
        diff = np.max(np.abs(ref - b[-1][2][key]))
        assert diff < tol * scale, (key, diff / scale)
    assert not np.array_equal(a[-1][2]["vx"], a[0][2]["vx"])        # the flow did move
    sa, sb = read_series(str(tmp_path / "a")), read_series(str(tmp_path / "b"))
    # the continued piece writes its rows at the straight run's interval (nsteps/200 of the
    # same total): at the times both have, the contraction force is the same, so the clock
    # came back with the restart
    common, ia, ib = np.intersect1d(sa["time"], sb["time"], return_indices=True)
    later = common > 0.0031
    # every row of the straight run after the restart has its twin in the continued piece
    assert np.count_nonzero(later) == np.count_nonzero(sa["time"] > 0.0031) > 50
    np.testing.assert_array_equal(sa["F1"][ia][later], sb["F1"][ib][later])
    assert sa["F1"].max() > 0


# the SPH box of test_restart.py (fluid around a stationary obstacle), its fixes with FIXARGS
SPH_BOX = SETUP + FIXES.replace("fix integrate fluid dmp/sph",
                                "fix integrate fluid dmp/sph FIXARGS") + "run 20\n"


@pytest.mark.parametrize("change, words", [
    ("set atom 7 d_rho 2200", "above maxdev 0.5"),
    # inf by arithmetic: LAMMPS 2025 refuses the literal 1e400 in set
    ("variable inf atom 1e300*1e300\nset atom 9 d_rho v_inf", "atom 9 (type 1) has density inf"),
    ("velocity all set 60 0 0 units box", "is above the acoustic limit"),
])
@pytest.mark.parametrize("nprocs", [1, 2])
def test_a_run_that_goes_wrong_is_stopped_at_the_next_check(plugin_built, tmp_path, change,
                                                           words, nprocs):
    """Mid-run: a density far off rho0, a density that is not finite, a flow speed that
    makes dt exceed 0.25 h/(c0 + |v|max): fix dmp/sph stops within 'check' steps and says
    which atom, what value and what to do, on 2 ranks too (the worst atom may sit on either;
    every rank reaches the same error, none hangs)."""
    deck = tmp_path / "box.in"
    deck.write_text(SPH_BOX.replace("FIXARGS", "check 10") + f"{change}\nrun 20\n")
    res = run_lmp(str(deck), check=False, nprocs=nprocs, timeout=120)
    assert res.returncode != 0
    out = res.stdout + res.stderr
    assert words in out, out[-2000:]
    assert re.search(r"reduce the time ?step", out)


def test_dtlimit_warn_reports_and_goes_on(plugin_built, tmp_path):
    deck = tmp_path / "box.in"
    deck.write_text(SPH_BOX.replace("FIXARGS", "dtlimit warn").replace("timestep 1e-6",
                                                                      "timestep 7e-6"))
    res = run_lmp(str(deck))
    assert "WARNING" in res.stdout and "above the acoustic limit" in res.stdout
    assert "Loop time" in res.stdout


def test_escaped_fluid_counts_only_fluid_beyond_the_walls():
    """Walls at |y| = 1 mm along a periodic 10 mm box, one bulged out to 3 mm: fluid inside
    or in the bulge is not counted, fluid beyond a wall is."""
    x = np.arange(0, 10e-3, 0.1e-3)
    wall_y = np.where((x > 4e-3) & (x < 6e-3), 3e-3, 1e-3)
    fx = np.array([1e-3, 5e-3, 5e-3, 8e-3, 8e-3])
    fy = np.array([0.5e-3, 2.5e-3, -0.5e-3, 1.3e-3, -1.02e-3])   # the 4th is out
    d = {"x": np.concatenate([x, x, fx]), "y": np.concatenate([wall_y, -wall_y, fy]),
         "type": np.concatenate([np.full(2 * len(x), 3), np.ones(len(fx), int)])}
    assert escaped_fluid((0, None, d), 0.1e-3, 10e-3, (1,), (3,)) == 1
    d["y"][-1] = -1.2e-3                                            # and now the 5th
    assert escaped_fluid((0, None, d), 0.1e-3, 10e-3, (1,), (3,)) == 2


def test_the_checks_change_nothing(plugin_built, tmp_path):
    """check 5 against check 0 over 40 steps on 2 ranks: identical positions and densities
    (the checks only read)."""
    out = {}
    for args in ("check 5", "check 0"):
        deck = tmp_path / f"{args.replace(' ', '')}.in"
        dump = tmp_path / f"{args.replace(' ', '')}.dump"
        deck.write_text(SPH_BOX.replace("FIXARGS", args) + "run 20\n" +
                        f"write_dump all custom {dump} id x y vx d_rho modify sort id "
                        "format float %.17g\n")
        run_lmp(str(deck), nprocs=2)
        out[args] = np.loadtxt(dump, skiprows=9)
    np.testing.assert_array_equal(out["check 5"], out["check 0"])
