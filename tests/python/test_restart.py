"""write_restart / read_restart continue a dmp/sph run bit for bit, noslip mode included."""
import numpy as np

from conftest import ROOT, run_lmp
from analysis.dumps import read_dump
from sph_box import DUMP, FIXES, SETUP


def test_restart_continues_exactly(plugin_built, tmp_path):
    straight = tmp_path / "straight.in"
    straight.write_text(SETUP + FIXES + "run 150\nwrite_restart {r}\nrun 150\n".format(
        r=tmp_path / "mid.restart") + DUMP.format(path=tmp_path / "straight.dump"))
    run_lmp(str(straight))
    resumed = tmp_path / "resumed.in"
    # the plugin and the state fix come back first; pair style, coefficients,
    # noslip mode and the fix's vest flag come from the restart file
    resumed.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\n"
                       f"read_restart {tmp_path / 'mid.restart'}\n"
                       f"include {ROOT}/inputs/include/sph_state.in\n" + FIXES + "run 150\n"
                       + DUMP.format(path=tmp_path / "resumed.dump"))
    out = run_lmp(str(resumed)).stdout
    assert "dmp/sph" in out
    a = read_dump(tmp_path / "straight.dump")
    b = read_dump(tmp_path / "resumed.dump")
    for key in ("x", "y", "vx", "vy", "d_rho", "d_drho"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_two_dmp_sph_substyles_are_refused(plugin_built, tmp_path):
    deck = tmp_path / "two.in"
    deck.write_text(SETUP.replace("pair_style dmp/sph noslip mirror\npair_coeff * * 1056 10 0.0035 2.5e-4",
                                  "pair_style hybrid dmp/sph dmp/sph\n"
                                  "pair_coeff 1 1 dmp/sph 1 1056 10 0.0035 2.5e-4\n"
                                  "pair_coeff 1 2 dmp/sph 2 1056 10 0.0035 2.5e-4\n"
                                  "pair_coeff 2 2 none") + FIXES + "run 0\n")
    res = run_lmp(str(deck), check=False)
    assert res.returncode != 0
    assert "pair_style dmp/sph may appear only once under pair_style hybrid" in res.stdout
