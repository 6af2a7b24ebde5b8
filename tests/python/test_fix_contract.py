"""fix dmp/contract: alternation, direction, waveforms, phase from simulation time."""
import numpy as np
import pytest

from lammps_session import new_lammps

F, T = 0.008, 3.0


def _scene(extra=""):
    lmp = new_lammps()
    for c in ["units si", "dimension 2", "boundary f f p", "atom_style atomic",
              "region b block -1 1 -1 1 -0.1 0.1 units box", "create_box 1 b",
              "create_atoms 1 single -0.5 0.5 0 units box",    # 1: section 1, above the axis
              "create_atoms 1 single -0.5 -0.5 0 units box",   # 2: section 1, below
              "create_atoms 1 single 0.5 0.5 0 units box",     # 3: section 2, above
              "create_atoms 1 single 0.5 -0.5 0 units box",    # 4: section 2, below
              "mass 1 1e-5", "pair_style zero 0.1", "pair_coeff * *",
              "group s1 id 1 2", "group s2 id 3 4",
              f"fix pulse all dmp/contract {F} 0.0 section1 s1 section2 s2 period {T} {extra}",
              "thermo_style custom step time f_pulse f_pulse[1] f_pulse[2]", "timestep 0.1"]:
        lmp.command(c)
    return lmp


def _fixval(lmp, index=None):
    """f_pulse (index None) or f_pulse[index+1], what thermo output reports."""
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR
    if index is None:
        return lmp.extract_fix("pulse", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
    return lmp.extract_fix("pulse", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, index)


def _fy(lmp):
    ids = lmp.numpy.extract_atom("id")
    return lmp.numpy.extract_atom("f")[np.argsort(ids), 1].copy()


def test_sections_alternate_and_push_toward_the_axis(plugin_built):
    lmp = _scene()
    lmp.command("run 10")    # t = 1.0: first half of the cycle
    np.testing.assert_allclose(_fy(lmp), [-F, F, 0, 0])
    assert _fixval(lmp, 0) == F and _fixval(lmp, 1) == 0.0
    assert _fixval(lmp) == pytest.approx(2 * F)
    lmp.command("run 10")    # t = 2.0: second half
    np.testing.assert_allclose(_fy(lmp), [0, 0, -F, F])
    lmp.command("run 12")    # t = 3.2: next cycle, section 1 again
    np.testing.assert_allclose(_fy(lmp), [-F, F, 0, 0])
    lmp.close()


def test_phase_follows_time_across_a_time_step_change(plugin_built):
    lmp = _scene()
    lmp.command("run 10")               # t = 1.0
    lmp.command("timestep 0.05")
    lmp.command("run 12")               # t = 1.6: past T/2 only if time, not steps, counts
    assert lmp.get_thermo("time") == pytest.approx(1.6)
    np.testing.assert_allclose(_fy(lmp), [0, 0, -F, F])
    lmp.close()


def test_smooth_waveform_and_total_distribution(plugin_built):
    lmp = _scene("waveform smooth distribute total")
    lmp.command("run 4")                # t = 0.4: phase 0.1333
    expect = F / 2 * np.sin(2 * np.pi * 0.4 / T) ** 2
    np.testing.assert_allclose(_fy(lmp), [-expect, expect, 0, 0], rtol=1e-12)
    assert _fixval(lmp) == pytest.approx(F * np.sin(2 * np.pi * 0.4 / T) ** 2)
    lmp.close()


def test_restart_continues_the_cycle(plugin_built, tmp_path):
    lmp = _scene()
    lmp.command("run 10")    # t = 1.0
    lmp.command(f"write_restart {tmp_path / 'c.restart'}")
    lmp.close()
    lmp = new_lammps()
    for c in [f"read_restart {tmp_path / 'c.restart'}", "pair_style zero 0.1", "pair_coeff * *",
              f"fix pulse all dmp/contract {F} 0.0 section1 s1 section2 s2 period {T}",
              "run 6"]:    # t = 1.6 (restart keeps time), a restart-naive phase would be 0.6
        lmp.command(c)
    # (LAMMPS 2021 itself restarts its clock at the restart step: time = 0.6)
    np.testing.assert_allclose(_fy(lmp), [0, 0, -F, F])
    lmp.command("run 15")    # t = 3.1: a new cycle, section 1
    np.testing.assert_allclose(_fy(lmp), [-F, F, 0, 0])
    lmp.close()


@pytest.mark.parametrize("args, message", [
    ("0.008 0.0 section1 s1", "needs 'F axis section1 G1 section2 G2'"),
    ("-1 0.0 section1 s1 section2 s2", "force F = -1 must be >= 0"),
    ("0.008 0.0 section1 nope section2 s2", "section1 group 'nope' does not exist"),
    ("0.008 0.0 section1 s1 section2 s2 period 0", "period 0 must be > 0"),
    ("0.008 0.0 section1 s1 section2 s2 waveform sine", "waveform 'sine' is not 'square' or 'smooth'"),
    ("0.008 0.0 section1 s1 section2 s2 phase 1", "unknown keyword 'phase'"),
])
def test_bad_fix_lines_are_named(plugin_built, tmp_path, args, message):
    from conftest import ROOT, run_lmp
    deck = tmp_path / "in.bad"
    deck.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\nunits si\ndimension 2\n"
                    "region b block -1 1 -1 1 -0.1 0.1 units box\ncreate_box 1 b\n"
                    "create_atoms 1 single 0 0.5 0 units box\nmass 1 1\n"
                    "group s1 id 1\ngroup s2 id 1\n"
                    f"fix pulse all dmp/contract {args}\n")
    res = run_lmp(str(deck), check=False)
    assert res.returncode != 0
    assert message in res.stdout, res.stdout[-800:]
