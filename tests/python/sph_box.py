"""A small SPH box (fluid around a stationary obstacle, dmp/sph with mirror walls) that
tests build on: SETUP (box, atoms, state, pair style), FIXES (groups, neighbours, fixes,
time step) and DUMP (a full-precision write_dump line with {path})."""
from conftest import ROOT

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
