"""The styles compute their SPH forces in mass*distance/time^2, with no unit conversion: the
same flow must come out of every unit style whose force unit that is (doc/pair_dmp_sph.md,
"Units"). Here si against cgs, all three pair styles, fix dmp/sph and a body force through
fix addforce; the unit styles where it is not the force unit are refused (bad_input_cases.py:
units-real, units-metal, units-electron-fsi)."""
import numpy as np

from conftest import run_lmp

# a 20 x 20 periodic box of the paper's fluid with sticky particles (dmp/lj42), a fixed solid
# block (dmp/fsi, mirror no-slip), a shear flow and a body force; L and M are the length and
# mass units per metre and per kilogram (time: seconds in both)
DECK = """
variable dx    equal 1e-4*${L}
variable h     equal 2.5*${dx}
variable rho0  equal 1056*${M}/${L}^3
variable c0    equal 10*${L}
variable mu    equal 0.0035*${M}/${L}
variable m     equal ${rho0}*${dx}*${dx}
variable K     equal 1e-4*${M}*${L}
variable eps   equal 1e-6*${M}*${L}
variable U     equal 0.04*${L}
variable g     equal 2e2*${L}
variable Ly    equal 20*${dx}
include ${dmp_root}/inputs/include/dmpvalve.in
units       ${style}
dimension   2
boundary    p p p
atom_style  atomic
atom_modify map array
region box block 0 ${Ly} 0 ${Ly} $(-0.5*v_dx) $(0.5*v_dx) units box
create_box 3 box
lattice sq ${dx} origin 0.5 0.5 0.0
create_atoms 1 box
include ${dmp_root}/inputs/include/sph_state.in
region obst block $(0.4*v_Ly) $(0.6*v_Ly) $(0.4*v_Ly) $(0.6*v_Ly) INF INF units box
group obst region obst
set group obst type 3
variable sticky atom (id%7==0)*(type==1)
group sticky variable sticky
set group sticky type 2
group fluid type 1 2
mass * ${m}
set group all d_rho ${rho0}
variable ux atom ${U}*sin(2*PI*y/${Ly})+0.1*${U}*cos(6*PI*x/${Ly})
variable uy atom 0.1*${U}*sin(4*PI*x/${Ly})
velocity fluid set v_ux v_uy 0.0
pair_style hybrid/overlay dmp/sph noslip mirror dmp/lj42 3.0 dmp/fsi noslip mirror
pair_coeff 1*2 1*2 dmp/sph ${rho0} ${c0} ${mu} ${h}
pair_coeff 2 2 dmp/lj42 ${eps} ${dx}
pair_coeff 1*2 3 dmp/fsi ${K} $(v_dx/2^(1/6)) ${mu} ${h}
pair_coeff 3 3 none
neighbor $(0.2*v_h) bin
fix integrate fluid dmp/sph
fix push fluid addforce $(v_m*v_g) 0.0 0.0
fix 2d fluid enforce2d
timestep 1e-6
write_dump all custom ${out}/${style}_start.dump id x y vx vy d_rho &
    modify sort id format float %.17g
run 400
write_dump all custom ${out}/${style}.dump id x y vx vy d_rho modify sort id format float %.17g
"""


def _run(tmp_path, style, L, M):
    deck = tmp_path / "units.in"
    deck.write_text(DECK)
    res = run_lmp(str(deck), dict(style=style, L=L, M=M, out=tmp_path))
    assert "Loop time" in res.stdout
    load = lambda name: np.loadtxt(tmp_path / name, skiprows=9)
    end, start = load(f"{style}.dump"), load(f"{style}_start.dump")
    # back to si: x, y, vx, vy in L per metre, density in M/L^3 per kg/m^3
    for a in (end, start):
        a[:, 1:5] /= L
        a[:, 5] /= M / L ** 3
    return start, end


def test_si_and_cgs_give_the_same_flow(plugin_built, tmp_path):
    (tmp_path / "si").mkdir()
    (tmp_path / "cgs").mkdir()
    s0, si = _run(tmp_path / "si", "si", 1, 1)
    c0, cgs = _run(tmp_path / "cgs", "cgs", 100, 1000)
    dx, vmax = 1e-4, np.abs(si[:, 3:5]).max()
    # the flow did something the units could get wrong: the fluid moved and was compressed
    assert np.abs(si[:, 1:3] - s0[:, 1:3]).max() > 1e-2 * dx
    assert np.abs(si[:, 3:5] - s0[:, 3:5]).max() > 0.1 * vmax
    assert np.abs(si[:, 5] / 1056 - 1).max() > 1e-3
    np.testing.assert_array_equal(si[:, 0], cgs[:, 0])
    assert np.abs(si[:, 1:3] - cgs[:, 1:3]).max() < 1e-9 * dx       # measured 7e-14
    assert np.abs(si[:, 3:5] - cgs[:, 3:5]).max() < 1e-9 * vmax     # measured 1.5e-12
    assert np.abs(si[:, 5] - cgs[:, 5]).max() < 1e-9 * 1056         # measured 1.1e-14
