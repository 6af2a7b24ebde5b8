"""write_restart / read_restart continue a dmp/sph run bit for bit, noslip mode included."""
import numpy as np

from analysis.validate import read_dump
from conftest import ROOT, run_lmp

SETUP = f"""
include {ROOT}/inputs/include/dmpvalve.in
units si
dimension 2
boundary p p p
atom_style atomic
atom_modify map array
region box block 0 2e-3 0 2e-3 -5e-5 5e-5 units box
create_box 2 box
lattice sq 1e-4 origin 0.5 0.5 0.0
create_atoms 1 box
include {ROOT}/inputs/include/sph_state.in
region obstacle block 8e-4 1.2e-3 8e-4 1.2e-3 INF INF units box
group obstacle region obstacle
set group obstacle type 2
mass * 1.056e-5
set group all d_rho 1056
velocity all create 3e12 4928 dist gaussian mom yes loop geom
velocity obstacle set 0 0 0
pair_style dmp/sph noslip mirror
pair_coeff * * 1056 10 0.0035 2.5e-4
"""

FIXES = """
group fluid type 1
group wall type 2
neighbor 5e-5 bin
neigh_modify every 1 delay 0 check yes exclude type 2 2
fix integrate fluid dmp/sph
fix walls wall dmp/sph stationary
fix 2d fluid enforce2d
timestep 1e-6
"""

DUMP = "write_dump all custom {path} id x y vx vy d_rho d_drho modify sort id format float %.17g\n"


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
