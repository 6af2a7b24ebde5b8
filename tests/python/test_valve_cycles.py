"""analysis.valve_cycles on a made-up run whose every per-cycle figure is known."""
import math

import numpy as np
import pytest

from analysis import valve_cycles as vc
from geometry.scene import ensure

T, DT = 2.0, 1e-3


@pytest.fixture(scope="module")
def tiny():
    return ensure("tiny", seed=1, quiet=True)


def made_up_run(folder, scene, ncycles=2):
    """Q = +1 mm^2/s over each first half but the last 0.2 s of it (-0.5), +0.25 over each
    second half; valve 1's gap falls linearly in its half from the rest gap to dx (tips
    touching) at a rate set per cycle, valve 2's stays open; Q1 turns backward 0.1 s into
    each first half; section 1 moves 0.1 mm inward per half and comes back in cycle 2."""
    dx = scene.dx
    t = np.arange(0, ncycles * T, 0.01)
    ph = np.mod(t, T)
    q = np.where(ph < T / 2, np.where(ph < T / 2 - 0.2, 1e-6, -0.5e-6), 0.25e-6)
    gap_rest = 3 * dx
    rate = np.where(t < T, 4 * dx, 2.5 * dx)                # dx per second
    gap1 = np.where(ph < T / 2, np.maximum(gap_rest - rate * ph, dx), gap_rest)
    gap2 = np.full_like(t, gap_rest)
    q1 = np.where((ph >= 0.1) & (ph < T / 2), -1e-6, 1e-6)
    q2 = np.full_like(t, 1e-6)
    cols = [t, q, np.full_like(t, 0.05), gap1, gap2, 0 * t, 0 * t, 0 * t, q1, q2]
    with open(folder / "valve_thermo.txt", "w") as fh:
        fh.write("# time Q vmax gap1 gap2 n_outside F1 F2 Q1 Q2\n")
        np.savetxt(fh, np.column_stack(cols), fmt="%.9g")
    (folder / "valve_run.txt").write_text(f"preset tiny\nseed 1\nperiod {T}\ndt {DT}\n")
    ft = np.arange(0, ncycles * T + 1e-9, 0.25)
    inward = np.where(ft <= T, ft / T * 1e-4 * 2, 2e-4 - (ft - T) / T * 1e-4)
    with open(folder / vc.FRAMES, "w") as fh:
        fh.write("time,field_speed,particle_speed,cells,flex1_inward,flex2_inward\n")
        for k, tt in enumerate(ft):
            fh.write(f"{tt},{0.01 * (1 + k % 3)},{0.05},10,{inward[k]},0\n")
    return dx


def test_every_figure_of_a_made_up_run(tmp_path, tiny):
    dx = made_up_run(tmp_path, tiny)
    rows = vc.cycles(str(tmp_path))
    assert [r["cycle"] for r in rows] == [1, 2]
    r1, r2 = rows
    # per cycle: forward 0.8 s x 1 + 1.0 s x 0.25, backward 0.2 s x 0.5 (rows of 0.01 s)
    assert r1["backflow"] == pytest.approx(0.1 / (0.8 + 0.25 + 0.1), rel=0.02)
    assert r1["net_half1_mm2"] == pytest.approx(0.8 - 0.1, rel=0.02)
    assert r1["net_half2_mm2"] == pytest.approx(0.25, rel=0.02)
    # valve 1 reaches dx between centres (0 between surfaces) in both cycles
    assert r1["gap1_dx"] == pytest.approx(0.0, abs=1e-9) and r2["gap1_dx"] == pytest.approx(0.0, abs=1e-9)
    assert r1["gap2_dx"] == pytest.approx(2.0) and r1["gap2_mm"] == pytest.approx(2 * dx * 1e3)
    # closed (surfaces within 0.5 dx: 1.5 dx between centres) at (3 - 1.5)/rate from the start,
    # the flow through valve 1 backward from 0.1 s: 0.375 - 0.1 in cycle 1, 0.6 - 0.1 in cycle 2
    assert r1["close1_s"] == pytest.approx(1.5 / 4 - 0.1, abs=0.011)
    assert r2["close1_s"] == pytest.approx(1.5 / 2.5 - 0.1, abs=0.011)
    assert math.isnan(r1["close2_s"])                          # Q2 never turns backward
    assert r1["flex1_in_half1_mm"] == pytest.approx(0.1) and r1["flex1_in_half2_mm"] == pytest.approx(0.2)
    assert r2["flex1_in_half2_mm"] == pytest.approx(0.1)       # recoiled by 0.1 mm in cycle 2
    assert r1["field_speed"] == pytest.approx(0.03) and r1["vmax"] == pytest.approx(0.05)
    md = vc.markdown(rows)
    assert "never" in md and md.count("\n") == 3


def test_a_series_of_an_older_deck_is_refused(tmp_path, tiny):
    made_up_run(tmp_path, tiny)
    lines = (tmp_path / "valve_thermo.txt").read_text().splitlines()
    old = ["# time Q vmax gap1 gap2 n_outside F1 F2"] + [" ".join(ln.split()[:8]) for ln in lines[1:]]
    (tmp_path / "valve_thermo.txt").write_text("\n".join(old) + "\n")
    with pytest.raises(ValueError, match="no Q1, Q2 columns"):
        vc.cycles(str(tmp_path))


def test_a_folder_without_frames_is_refused(tmp_path, tiny):
    made_up_run(tmp_path, tiny)
    (tmp_path / vc.FRAMES).unlink()
    with pytest.raises(ValueError, match="neither valve.dump nor"):
        vc.cycles(str(tmp_path))


def test_the_damping_study_redoes_its_table_from_saved_series(tmp_path, tiny):
    from bench import valve_damping as vd
    run, save = tmp_path / "run", tmp_path / "save"
    run.mkdir()
    made_up_run(run, tiny)
    with open(run / "valve_run.txt", "a") as fh:
        fh.write("geom /some/checkout/build/valve/tiny-s1\n")
    vd.save_case(str(run), str(save / "mixed"))
    assert "geom build/valve/tiny-s1\n" in (save / "mixed" / "valve_run.txt").read_text()
    md = vd.table(vd.parse_args(["--preset", "tiny", "--cases", "mixed", "--from-saved",
                                 "--save", str(save)]))
    assert md.count("| mixed |") == 2
    assert (save / "cycles.csv").read_text().count("\n") == 3
    with pytest.raises(SystemExit):
        vd.parse_args(["--cases", "mixed", "--F-calib", "bond=0.3"])


def test_F_calib_for_the_paper_field_speed(tmp_path, tiny):
    from bench import valve_damping as vd
    made_up_run(tmp_path, tiny)
    with open(tmp_path / "valve_run.txt", "a") as fh:
        fh.write(f"F {0.2 * tiny.F_table1!r}\n")
    F_calib, fs, t, new = vd.calibration(str(tmp_path))
    assert F_calib == pytest.approx(0.2) and fs == pytest.approx(0.03) and t == pytest.approx(0.5)
    assert new == pytest.approx(0.2 * (0.04 / 0.03) ** (1 / 0.94))
